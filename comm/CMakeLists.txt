find_package(cereal 1.3 REQUIRED)

# The wire format between the server and agent processes: frame header and payloads.
add_library(ascari_comm STATIC src/frame_codec.cpp)
target_include_directories(ascari_comm PUBLIC src)
target_link_libraries(ascari_comm PUBLIC cereal::cereal)

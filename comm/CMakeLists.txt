# The wire formats: frames between the server and agent processes, and observer frames.
add_library(ascari_comm STATIC src/frame_buffer.cpp src/frame_codec.cpp src/mailbox.cpp src/mail_frames.cpp src/observer_format.cpp src/publication.cpp)
target_include_directories(ascari_comm PUBLIC src)
target_link_libraries(ascari_comm PUBLIC ascari_plugin_api cereal::cereal)

install(DIRECTORY include/ascari DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

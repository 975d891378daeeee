install(DIRECTORY include/ascari DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Hosting a control law: shared by the server (agents as threads) and agent processes.
add_library(ascari_agent STATIC src/control_law_host.cpp)
target_include_directories(ascari_agent PUBLIC src)
target_link_libraries(ascari_agent PUBLIC ascari_core)

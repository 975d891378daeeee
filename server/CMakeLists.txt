add_library(ascari_server STATIC
  src/agent_server.cpp
  src/channel_chain.cpp
  src/message_router.cpp
  src/engine.cpp
  src/record_writer.cpp
  src/server_cli.cpp
  src/simulation_run.cpp
  src/worker_pool.cpp)
target_include_directories(ascari_server PUBLIC src)
target_link_libraries(ascari_server PUBLIC ascari_agent ascari_comm Boost::headers Threads::Threads PRIVATE CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(ascari_server PRIVATE ASCARI_VERSION="${PROJECT_VERSION}")

add_executable(ascari-server main.cpp)
target_link_libraries(ascari-server PRIVATE ascari_server)
install(TARGETS ascari-server)

add_executable(ascari-launch launch.cpp src/launcher.cpp)
target_include_directories(ascari-launch PRIVATE src)
target_link_libraries(ascari-launch PRIVATE ascari_core)
install(TARGETS ascari-launch)
install(DIRECTORY include/ascari DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

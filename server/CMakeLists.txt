add_library(ascari_server STATIC
  src/agent_server.cpp
  src/channel_chain.cpp
  src/message_router.cpp
  src/engine.cpp
  src/ground_truth.cpp
  src/world_plugin_host.cpp
  src/observer_control.cpp
  src/observer_server.cpp
  src/observer_world.cpp
  src/real_agents.cpp
  src/record_writer.cpp
  src/trace_summary.cpp
  src/trace_writer.cpp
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

# Experiment sweeps: many ascari-server runs, one CSV, plots (gnuplot).
add_library(ascari_sweep STATIC src/sweep.cpp)
target_include_directories(ascari_sweep PUBLIC src)
target_link_libraries(ascari_sweep PUBLIC ascari_core PRIVATE fmt::fmt nlohmann_json::nlohmann_json yaml-cpp)
add_executable(ascari-sweep sweep_main.cpp)
target_link_libraries(ascari-sweep PRIVATE ascari_sweep CLI11::CLI11)
install(TARGETS ascari-sweep)

# Per-message traces, summed up.
add_executable(ascari-trace trace_main.cpp)
target_link_libraries(ascari-trace PRIVATE ascari_server CLI11::CLI11)
install(TARGETS ascari-trace)

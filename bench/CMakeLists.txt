find_package(benchmark 1.7 REQUIRED)

# Micro-benchmarks: ns per agent-step of the integrators, the expression map and the native
# dynamics plugin, and of one control-law call.
add_executable(bench_dynamics bench_dynamics.cpp)
target_link_libraries(bench_dynamics PRIVATE ascari_server benchmark::benchmark)
target_compile_definitions(bench_dynamics PRIVATE ASCARI_PLUGIN_DIR="${ASCARI_PLUGIN_OUTPUT_DIRECTORY}")
add_dependencies(bench_dynamics go_to_goal unicycle)

# Whole-engine figures: the paper's 30-robot scenario, 1,000 agents, memory for 10,000.
add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE ascari_server fmt::fmt)
target_compile_definitions(bench_engine PRIVATE ASCARI_PLUGIN_DIR="${ASCARI_PLUGIN_OUTPUT_DIRECTORY}")
add_dependencies(bench_engine go_to_goal unicycle)

# The raw lockstep ceiling: one server thread and K forked client processes exchanging one
# state frame and one command frame per step over plain blocking TCP sockets (no Asio, no engine).
add_executable(bench_lockstep_raw bench_lockstep_raw.cpp)
target_link_libraries(bench_lockstep_raw PRIVATE ascari_comm fmt::fmt)

# Communication at scale: 10,000 beacons with range (real-time factor, deliveries/s), the
# start-up of that world, and ns per delivery as N grows at constant density.
add_executable(bench_beacons bench_beacons.cpp)
target_link_libraries(bench_beacons PRIVATE ascari_server fmt::fmt)
target_compile_definitions(bench_beacons PRIVATE ASCARI_PLUGIN_DIR="${ASCARI_PLUGIN_OUTPUT_DIRECTORY}")
add_dependencies(bench_beacons beacon range drop delay line_of_sight radio)

# Channel stages (issue 5): ns per message and per (message, receiver) pair of each bundled
# stage, through MessageRouter::route() with the plugins loaded by dlopen.
add_executable(bench_channels bench_channels.cpp)
target_link_libraries(bench_channels PRIVATE ascari_server fmt::fmt)
target_compile_definitions(bench_channels PRIVATE ASCARI_PLUGIN_DIR="${ASCARI_PLUGIN_OUTPUT_DIRECTORY}")
add_dependencies(bench_channels ideal range drop delay bandwidth burst_loss radio schedule line_of_sight)

# The viewer: what painting one frame costs, by layer.
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE ascari_viewer fmt::fmt)

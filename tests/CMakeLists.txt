find_package(GTest 1.12 REQUIRED)
include(GoogleTest)

# Deliberately broken and instrumented plugins for the loader and engine tests.
add_subdirectory(plugins)

set(ASCARI_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

add_library(ascari_test_support STATIC support/process.cpp support/record.cpp)
target_include_directories(ascari_test_support PUBLIC support)
target_link_libraries(ascari_test_support PUBLIC GTest::gtest)
target_compile_definitions(ascari_test_support PRIVATE ASCARI_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

function(ascari_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ascari_server ascari_test_support GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    ASCARI_TEST_DATA_DIR="${ASCARI_TEST_DATA_DIR}"
    ASCARI_PLUGIN_DIR="${ASCARI_PLUGIN_OUTPUT_DIRECTORY}"
    ASCARI_TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/plugins"
    ASCARI_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(${name} go_to_goal unicycle ascari_test_plugins ascari-server)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
endfunction()

ascari_add_test(test_core
  core/test_value.cpp
  core/test_expression.cpp
  core/test_trig.cpp
  core/test_integration.cpp
  core/test_plugin_loader.cpp)
ascari_add_test(test_config config/test_world_loader.cpp config/test_bad_configs.cpp)
ascari_add_test(test_engine server/test_engine.cpp server/test_cli.cpp server/test_ground_truth.cpp server/test_world_plugins.cpp
  server/test_worker_pool.cpp)
add_dependencies(test_engine ascari-trace ascari-launch ascari-agent beacon range drop)
ascari_add_test(test_wire comm/test_wire.cpp comm/test_publication.cpp)
ascari_add_test(test_channels channels/test_channel_models.cpp channels/test_channel_runs.cpp channels/test_topic_chains.cpp
  channels/allocation_counter.cpp)
add_dependencies(test_channels ideal range drop delay bandwidth burst_loss radio schedule line_of_sight beacon)
ascari_add_test(test_transceiver comm/test_transceiver.cpp)
ascari_add_test(test_messaging comm/test_messaging.cpp server/test_idle_laws.cpp)
add_dependencies(test_messaging ascari-agent)
ascari_add_test(test_applications applications/test_consensus_rendezvous.cpp applications/test_collision_avoidance.cpp)
add_dependencies(test_applications consensus rendezvous collision_avoidance range drop)
ascari_add_test(test_traffic_control applications/test_traffic_control.cpp)
add_dependencies(test_traffic_control traffic_control traffic_map range drop delay ascari-launch ascari-agent)
ascari_add_test(test_task_assignment applications/test_task_assignment.cpp)
add_dependencies(test_task_assignment task_assignment tasks range drop ascari-launch ascari-agent)
ascari_add_test(test_sweep experiments/test_sweep.cpp)
add_dependencies(test_sweep ascari-sweep beacon ideal drop)
ascari_add_test(test_direct_links comm/test_direct_links.cpp)
add_dependencies(test_direct_links ascari-agent beacon)

# A message type cereal cannot serialise is refused at compile time, with a readable message.
get_target_property(ascari_api_includes ascari_plugin_api INTERFACE_INCLUDE_DIRECTORIES)
list(TRANSFORM ascari_api_includes REPLACE "\\$<BUILD_INTERFACE:(.*)>" "\\1")
list(FILTER ascari_api_includes EXCLUDE REGEX "INSTALL_INTERFACE")
list(TRANSFORM ascari_api_includes PREPEND "-I")
add_test(NAME transceiver_refuses_unserializable_types
  COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only ${ascari_api_includes} ${CMAKE_CURRENT_SOURCE_DIR}/comm/not_serializable.cpp)
set_tests_properties(transceiver_refuses_unserializable_types PROPERTIES
  WILL_FAIL FALSE PASS_REGULAR_EXPRESSION "T must be serializable by cereal")
ascari_add_test(test_agent_processes server/test_agent_processes.cpp)
add_dependencies(test_agent_processes ascari-agent ascari-launch beacon)
ascari_add_test(test_real_agents server/test_real_agents.cpp)
add_dependencies(test_real_agents ascari-agent beacon)

# A control law built out of tree against the installed package (find_package(ascari)).
add_test(NAME out_of_tree_control_law COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree/check.sh ${PROJECT_BINARY_DIR})
set_tests_properties(out_of_tree_control_law PROPERTIES TIMEOUT 300)

# A short bounded libFuzzer run of the frame decoder (clang from Debian); longer runs:
# tests/fuzz/run_fuzz.sh SECONDS
add_test(NAME fuzz_frame_decoder_short COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh 20)
set_tests_properties(fuzz_frame_decoder_short PROPERTIES TIMEOUT 300 ENVIRONMENT "FUZZ_WORK=${CMAKE_CURRENT_BINARY_DIR}/fuzz")

# Server and agent processes on two hosts (network namespaces joined by veth), with a token.
add_test(NAME distributed_two_hosts COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/distributed/two_hosts.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set_tests_properties(distributed_two_hosts PROPERTIES TIMEOUT 120)

add_subdirectory(hardware)
add_subdirectory(viewer)
add_subdirectory(gui)

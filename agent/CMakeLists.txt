install(DIRECTORY include/ascari DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Hosting a control law: shared by the server (agents as threads) and agent processes.
add_library(ascari_agent STATIC src/control_law_host.cpp)
target_include_directories(ascari_agent PUBLIC src)
target_link_libraries(ascari_agent PUBLIC ascari_core)

# An agent process: the client loop over TCP, and ascari-agent's command line.
# A real agent (SIMULATED: 0): the same control law in real time, over UDP, on a robot.
add_library(ascari_agent_process STATIC src/agent_process.cpp src/agent_cli.cpp src/real_agent.cpp src/direct_link.cpp)
target_link_libraries(ascari_agent_process PUBLIC ascari_agent ascari_comm ascari_serial Boost::headers Threads::Threads PRIVATE CLI11::CLI11)

add_executable(ascari-agent main.cpp)
target_link_libraries(ascari-agent PRIVATE ascari_agent_process)
install(TARGETS ascari-agent)

# Real robots over a serial port: the host side of the protocol in firmware/ascari_robot.
add_library(ascari_serial STATIC src/serial_robot.cpp src/serial_agent_io.cpp)
target_include_directories(ascari_serial PUBLIC src ${PROJECT_SOURCE_DIR}/firmware/ascari_robot)
target_link_libraries(ascari_serial PUBLIC Boost::headers Threads::Threads)

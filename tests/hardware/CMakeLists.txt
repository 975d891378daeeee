# Hardware in the loop: the serial protocol and the firmware's logic on the PC, the host
# driver's failure paths, and the firmware itself in simavr (ascari-robot-sim) driven by the
# real host driver over a pty.
ascari_add_test(test_serial test_serial_protocol.cpp test_robot_logic.cpp test_serial_rules.cpp test_serial_driver.cpp)
target_link_libraries(test_serial PRIVATE ascari_serial util)

if(ASCARI_FIRMWARE_ELF AND TARGET ascari-robot-sim)
  ascari_add_test(test_firmware_sim test_firmware_sim.cpp robot_bench.cpp)
  target_link_libraries(test_firmware_sim PRIVATE ascari_serial)
  target_compile_definitions(test_firmware_sim PRIVATE
    ASCARI_ROBOT_SIM="$<TARGET_FILE:ascari-robot-sim>" ASCARI_FIRMWARE_ELF="${ASCARI_FIRMWARE_ELF}")
  add_dependencies(test_firmware_sim ascari-robot-sim ascari_robot_firmware)
  ascari_add_test(test_real_agent_robot test_real_agent_robot.cpp robot_bench.cpp)
  target_link_libraries(test_real_agent_robot PRIVATE ascari_serial)
  target_compile_definitions(test_real_agent_robot PRIVATE
    ASCARI_ROBOT_SIM="$<TARGET_FILE:ascari-robot-sim>" ASCARI_FIRMWARE_ELF="${ASCARI_FIRMWARE_ELF}")
  add_dependencies(test_real_agent_robot ascari-robot-sim ascari_robot_firmware ascari-agent)
else()
  message(STATUS "no firmware or no libsimavr: the firmware-in-simavr tests are not built")
endif()

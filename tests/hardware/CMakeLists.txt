# Hardware in the loop: the serial protocol and the firmware's logic on the PC, the host
# driver's failure paths, and the firmware itself in simavr (ascari-robot-sim) driven by the
# real host driver over a pty.
ascari_add_test(test_serial test_serial_protocol.cpp test_robot_logic.cpp test_serial_rules.cpp test_serial_driver.cpp)
target_link_libraries(test_serial PRIVATE ascari_serial util)

if(ASCARI_FIRMWARE_ELF AND TARGET ascari-robot-sim)
  # A test with the firmware running in ascari-robot-sim (tests/hardware/robot_bench.*).
  function(ascari_add_firmware_test name)
    ascari_add_test(${name} ${name}.cpp robot_bench.cpp)
    target_link_libraries(${name} PRIVATE ascari_serial)
    target_compile_definitions(${name} PRIVATE
      ASCARI_ROBOT_SIM="$<TARGET_FILE:ascari-robot-sim>" ASCARI_FIRMWARE_ELF="${ASCARI_FIRMWARE_ELF}")
    add_dependencies(${name} ascari-robot-sim ascari_robot_firmware)
  endfunction()
  ascari_add_firmware_test(test_firmware_sim)
  ascari_add_firmware_test(test_real_agent_robot)
  add_dependencies(test_real_agent_robot ascari-agent)
  # A real agent on the firmware and simulated agents in one world, through ascari-server.
  ascari_add_firmware_test(test_mixed_world)
  add_dependencies(test_mixed_world ascari-agent collision_avoidance)
else()
  message(STATUS "no firmware or no libsimavr: the firmware-in-simavr tests are not built")
endif()

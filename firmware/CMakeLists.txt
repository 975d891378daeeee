# The robot firmware: the Arduino Uno sketch in ascari_robot/, built with Debian's avr-gcc and
# Arduino AVR core (gcc-avr, avr-libc, arduino-core-avr) into build/firmware/ascari_robot.hex,
# the file avrdude flashes (docs/hardware.md). Then the simavr runner that tests it (sim/).
# Either is skipped, with a message, when its tools are missing.

find_program(ASCARI_AVR_GCC avr-gcc)
find_program(ASCARI_AVR_GXX avr-g++)
find_program(ASCARI_AVR_AR avr-gcc-ar)
find_program(ASCARI_AVR_OBJCOPY avr-objcopy)
set(ASCARI_ARDUINO_AVR_DIR /usr/share/arduino/hardware/arduino/avr CACHE PATH
  "The Arduino AVR core: the folder holding cores/arduino and variants/standard")

set(ASCARI_FIRMWARE_ELF "")
if(NOT (ASCARI_AVR_GCC AND ASCARI_AVR_GXX AND ASCARI_AVR_AR AND ASCARI_AVR_OBJCOPY))
  message(STATUS "avr-gcc not found (Debian: gcc-avr avr-libc): the robot firmware is not built")
elseif(NOT EXISTS "${ASCARI_ARDUINO_AVR_DIR}/cores/arduino/Arduino.h")
  message(STATUS "the Arduino AVR core is not in ${ASCARI_ARDUINO_AVR_DIR} (Debian: arduino-core-avr): the robot firmware is not built")
else()
  set(core_dir "${ASCARI_ARDUINO_AVR_DIR}/cores/arduino")
  set(board_flags -mmcu=atmega328p -DF_CPU=16000000L -DARDUINO=10819 -DARDUINO_AVR_UNO -DARDUINO_ARCH_AVR
    -Os -flto -ffunction-sections -fdata-sections -I${core_dir} -I${ASCARI_ARDUINO_AVR_DIR}/variants/standard)
  # What the Arduino IDE uses; Debian's WString.cpp needs DECIMAL_DIG.
  set(cxx_flags -std=gnu++11 -fno-exceptions -fno-threadsafe-statics -DDECIMAL_DIG=__DECIMAL_DIG__)
  set(out "${CMAKE_CURRENT_BINARY_DIR}")

  # One object per source, with its header dependencies.
  function(ascari_avr_object source object)
    get_filename_component(ext "${source}" LAST_EXT)
    if(ext STREQUAL ".c")
      set(compile ${ASCARI_AVR_GCC} -std=gnu11)
    elseif(ext STREQUAL ".S")
      set(compile ${ASCARI_AVR_GCC} -x assembler-with-cpp)
    elseif(ext STREQUAL ".ino")
      set(compile ${ASCARI_AVR_GXX} -x c++ ${cxx_flags} -Wall -Wextra)
    else()
      set(compile ${ASCARI_AVR_GXX} ${cxx_flags} -fpermissive)  # the core as the IDE builds it
    endif()
    add_custom_command(OUTPUT "${object}"
      COMMAND ${compile} ${board_flags} -MMD -MF "${object}.d" -c "${source}" -o "${object}"
      DEPENDS "${source}" DEPFILE "${object}.d"
      COMMENT "avr: ${source}" VERBATIM)
  endfunction()

  file(GLOB core_sources "${core_dir}/*.c" "${core_dir}/*.cpp" "${core_dir}/*.S")
  set(core_objects "")
  foreach(source IN LISTS core_sources)
    get_filename_component(name "${source}" NAME)
    ascari_avr_object("${source}" "${out}/core/${name}.o")
    list(APPEND core_objects "${out}/core/${name}.o")
  endforeach()
  file(MAKE_DIRECTORY "${out}/core")
  add_custom_command(OUTPUT "${out}/core.a"
    COMMAND ${CMAKE_COMMAND} -E rm -f "${out}/core.a"
    COMMAND ${ASCARI_AVR_AR} rcs "${out}/core.a" ${core_objects}
    DEPENDS ${core_objects} VERBATIM)

  set(sketch "${CMAKE_CURRENT_SOURCE_DIR}/ascari_robot/ascari_robot.ino")
  ascari_avr_object("${sketch}" "${out}/ascari_robot.ino.o")
  add_custom_command(OUTPUT "${out}/ascari_robot.elf"
    COMMAND ${ASCARI_AVR_GCC} -mmcu=atmega328p -Os -flto -fuse-linker-plugin -Wl,--gc-sections
      "${out}/ascari_robot.ino.o" "${out}/core.a" -lm -o "${out}/ascari_robot.elf"
    DEPENDS "${out}/ascari_robot.ino.o" "${out}/core.a" VERBATIM)
  add_custom_command(OUTPUT "${out}/ascari_robot.hex"
    COMMAND ${ASCARI_AVR_OBJCOPY} -O ihex -R .eeprom "${out}/ascari_robot.elf" "${out}/ascari_robot.hex"
    DEPENDS "${out}/ascari_robot.elf" VERBATIM)
  add_custom_target(ascari_robot_firmware ALL DEPENDS "${out}/ascari_robot.hex")
  set(ASCARI_FIRMWARE_ELF "${out}/ascari_robot.elf")
endif()
set(ASCARI_FIRMWARE_ELF "${ASCARI_FIRMWARE_ELF}" PARENT_SCOPE)

add_subdirectory(sim)

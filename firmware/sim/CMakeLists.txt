# ascari-robot-sim: the firmware on a simulated Uno (libsimavr), its serial port on a pty.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(SIMAVR QUIET IMPORTED_TARGET simavr)
endif()
if(NOT SIMAVR_FOUND)
  message(STATUS "libsimavr not found (Debian: libsimavr-dev libelf-dev): ascari-robot-sim is not built")
  return()
endif()

add_executable(ascari-robot-sim ascari_robot_sim.cpp simulated_uno.cpp)
target_include_directories(ascari-robot-sim PRIVATE ../ascari_robot)
target_link_libraries(ascari-robot-sim PRIVATE PkgConfig::SIMAVR CLI11::CLI11 util)
install(TARGETS ascari-robot-sim)

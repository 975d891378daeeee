cmake_minimum_required(VERSION 3.25)
project(ascari VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g -DNDEBUG")

include(GNUInstallDirs)
# The build tree mirrors the install tree (bin/, lib/ascari/plugins/) so that executables find
# the bundled plugins relative to themselves, built or installed.
set(ASCARI_PLUGIN_SUBDIR "${CMAKE_INSTALL_LIBDIR}/ascari/plugins")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(ASCARI_PLUGIN_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/${ASCARI_PLUGIN_SUBDIR}")
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# Boost 1.74's Asio does not compile its coroutine support under C++20 with GCC 12.
add_compile_definitions(BOOST_ASIO_DISABLE_CO_AWAIT)
add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Threads REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(muparser 2.3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(cereal 1.3 REQUIRED)
find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets Network)  # the viewer and the GUI

include(cmake/AscariPlugin.cmake)

option(ASCARI_BUILD_TESTS "Build the test suite" ON)
option(ASCARI_BUILD_BENCHMARKS "Build the benchmarks" ON)

add_subdirectory(core)
add_subdirectory(comm)
add_subdirectory(agent)
add_subdirectory(server)
add_subdirectory(plugins)
add_subdirectory(viewer)
add_subdirectory(gui)
add_subdirectory(firmware)

if(ASCARI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ASCARI_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The CMake package plugin authors use: find_package(ascari) + ascari_add_control_law(...).
include(CMakePackageConfigHelpers)
install(EXPORT ascariTargets NAMESPACE ascari:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ascari)
configure_package_config_file(cmake/ascariConfig.cmake.in
  "${PROJECT_BINARY_DIR}/ascariConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ascari
  PATH_VARS ASCARI_PLUGIN_SUBDIR)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/ascariConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/ascariConfig.cmake" "${PROJECT_BINARY_DIR}/ascariConfigVersion.cmake"
  cmake/AscariPlugin.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ascari)

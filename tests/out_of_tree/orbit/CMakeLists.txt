# A control law built outside the ASCARI tree, against the installed package: this is all a
# plugin author's CMakeLists.txt needs.
cmake_minimum_required(VERSION 3.16)
project(orbit_law LANGUAGES CXX)

find_package(ascari REQUIRED)
ascari_add_control_law(orbit orbit.cpp)

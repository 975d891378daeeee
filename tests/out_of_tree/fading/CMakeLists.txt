# A channel plugin built outside the ASCARI tree, against the installed package.
cmake_minimum_required(VERSION 3.16)
project(fading_channel LANGUAGES CXX)

find_package(ascari REQUIRED)
ascari_add_plugin(fading fading.cpp)

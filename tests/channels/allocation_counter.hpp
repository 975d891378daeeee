// How many times the program called operator new so far (see allocation_counter.cpp).
#pragma once

#include <atomic>
#include <cstddef>

std::size_t allocation_count();

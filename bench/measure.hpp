// What the benchmarks share to measure on a machine others use too: waiting for it to be
// quiet, and the median of repeated runs.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace ascari::bench {

// Until the machine was >= 90% idle over 3 s, or 5 minutes have passed.
inline void wait_idle(const char* program) {
  auto read = [](std::uint64_t& total, std::uint64_t& idle) {
    std::ifstream stat("/proc/stat");
    std::string cpu;
    stat >> cpu;
    std::uint64_t v[8] = {};
    for (auto& x : v) stat >> x;
    total = 0;
    for (auto x : v) total += x;
    idle = v[3];
  };
  for (int n = 0; n < 100; ++n) {
    std::uint64_t t0, i0, t1, i1;
    read(t0, i0);
    std::this_thread::sleep_for(std::chrono::seconds(3));
    read(t1, i1);
    if ((i1 - i0) * 100 >= 90 * (t1 - t0)) return;
  }
  fmt::print(stderr, "{}: the machine stayed busy; measuring anyway\n", program);
}

// Sorts v (non-empty) and returns its median.
inline double sorted_median(std::vector<double>& v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

}  // namespace ascari::bench

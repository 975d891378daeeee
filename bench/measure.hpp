// What the benchmarks share to measure on a machine others use too: waiting for it to be
// quiet, what the machine gave while measuring (CPU time stolen by the hypervisor, memory
// latency), and the median of repeated runs.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <numeric>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace ascari::bench {

// All CPUs' time since boot, in clock ticks, from the first line of /proc/stat.
struct CpuTimes {
  std::uint64_t total = 0, idle = 0, steal = 0;

  static CpuTimes now() {
    std::ifstream stat("/proc/stat");
    std::string cpu;
    stat >> cpu;
    std::uint64_t v[8] = {};  // user nice system idle iowait irq softirq steal
    for (auto& x : v) stat >> x;
    CpuTimes t;
    t.total = std::accumulate(std::begin(v), std::end(v), std::uint64_t{0});
    t.idle = v[3];
    t.steal = v[7];
    return t;
  }
};

// % of the CPU time between two readings that the hypervisor gave to other machines: on a
// shared virtual machine, a second thread's time may go there (0 where nothing is counted).
inline double stolen_percent(const CpuTimes& before, const CpuTimes& after) {
  const std::uint64_t total = after.total - before.total;
  return total > 0 ? 100.0 * static_cast<double>(after.steal - before.steal) / static_cast<double>(total) : 0;
}

// Until the machine was >= 90% idle over 3 s, or 5 minutes have passed.
inline void wait_idle(const char* program) {
  for (int n = 0; n < 100; ++n) {
    const CpuTimes before = CpuTimes::now();
    std::this_thread::sleep_for(std::chrono::seconds(3));
    const CpuTimes after = CpuTimes::now();
    if ((after.idle - before.idle) * 100 >= 90 * (after.total - before.total)) return;
  }
  fmt::print(stderr, "{}: the machine stayed busy; measuring anyway\n", program);
}

// ns per load of a chain of dependent loads through `mib` MiB, one 64-byte line at random
// after another: what a cache miss costs now. On a shared machine the last-level cache left
// to us, and so this figure over a few MiB, changes from hour to hour.
inline double memory_latency_ns(std::size_t mib) {
  constexpr std::size_t per_line = 64 / sizeof(std::size_t);
  const std::size_t lines = mib * 1024 * 1024 / 64;
  std::vector<std::size_t> order(lines);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::shuffle(order.begin() + 1, order.end(), std::mt19937_64(1));
  std::vector<std::size_t> next(lines * per_line);
  for (std::size_t i = 0; i < lines; ++i) next[order[i] * per_line] = order[(i + 1) % lines] * per_line;
  constexpr long loads = 4'000'000;
  std::size_t at = 0;
  for (std::size_t i = 0; i < lines; ++i) at = next[at];  // once round, into the caches
  const auto start = std::chrono::steady_clock::now();
  for (long i = 0; i < loads; ++i) at = next[at];
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Stored where the compiler must assume it is read, so that the loads are not optimised away.
  volatile std::size_t end_of_chain = at;
  static_cast<void>(end_of_chain);
  return seconds * 1e9 / static_cast<double>(loads);
}

// Sorts v (non-empty) and returns its median.
inline double sorted_median(std::vector<double>& v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

}  // namespace ascari::bench

// Communication at scale (issue 4, section 7), printed one figure per line:
//   rtf      10,000 beacons (unicycles, beacon every 0.1 s, offsets spread over the period)
//            at random in 1 km x 1 km, COMMUNICATION_AREA circle(10), COMMUNICATION [range],
//            TIME_STEP 0.01, control at every step: real-time factor and deliveries/s with 1
//            and 2 engine threads; the same with every beacon sending in the same step (no
//            offsets); for reference, the same beacons never sending (1 thread); and (also
//            as part 10hz) the control laws at the beacons' rate, CONTROL_PERIOD 0.1
//   native   the rtf world, offsets spread, with `dynamics: unicycle` (the bundled plugin)
//            instead of the DYNAMIC_MAP, on 1 and 2 threads
//   startup  that world: seconds from config text to the first step done (parse_world +
//            PluginLoader + Engine construction + one step), and each part
//   los      (issue 5) the rtf world, offsets spread, with COMMUNICATION [range, line_of_sight,
//            radio] and 200 walls at random in the square (OBSTACLES; centres and directions
//            uniform, 50 m long, a fixed seed); radio with exponent 3.5, shadowing 6 dB, noise
//            floor -80 dBm, sensitivity -85 dBm (the rest default), which lets about 73% of the
//            in-range pairs through: real-time factor on 1 and 2 threads, and the same world
//            with [range] only in the same run for reference
//   cost     ns of wall time per delivered message (whole steps / deliveries) for N = 300,
//            1000, 3000, 10000 at constant density (side 1 km * sqrt(N / 10000)), with
//            [range] and with [range, drop 0.1, delay 0.05]; 1 thread. Also the messaging
//            part alone: the same minus the step time of the world with silent beacons
// Usage: bench_beacons [SECONDS per measurement, default 2] [RUNS, default 1] [PARTS, default
//        rtf,startup,cost; for profiling, spreadT, syncT and silentT are only the offsets-spread,
//        the all-in-one-step or the silent case of rtf on T = 1 or 2 threads, 10hzT the 10 Hz
//        case on T threads, losT only the [range, line_of_sight, radio] case of los on T threads, cost:N only
//        [range] and chain:N only [range, drop, delay] at N = 300, 1000, 3000 or 10000]
// Each run first prints what a cache miss costs then (a chain of loads through 8 MiB), and each
// real-time figure the share of CPU time the hypervisor took: on a shared virtual machine both
// change from hour to hour. With RUNS > 1 every run makes all its parts in turn, then the
// medians (min-max) over the runs are printed. BENCH_WAIT_IDLE=1 waits before each run until
// the CPUs were >= 90% idle over 3 s (at most 5 minutes), as bench_processes.sh does.
#include "engine.hpp"
#include "measure.hpp"
#include "scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace {

using namespace ascari;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// N beacons at rand positions in a SIDE x SIDE square (metres), broadcasting every 0.1 s from
// `offset` on: with spread (0.1*i/N) a tenth of them send at each step, with none (0) all send
// at the steps k = 0, 10, 20, ..., with silent (far beyond any run) none sends. They drive slow
// circles (v 1 m/s, w 0.1 rad/s, radius 10 m), so the positions the range stage sees change at
// every step.
const std::string spread = "'0.1*i/N'", none = "0", silent = "1000000";
// The unicycle as the paper's DYNAMIC_MAP (the headline figures), or as the bundled plugin.
const std::string expression_map = "DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}",
                  native_unicycle = "dynamics: unicycle";
std::string beacon_world(std::size_t agents, double side, const std::string& offset, const std::string& communication,
                         double control_period = 0.01, const std::string& dynamics = expression_map) {
  std::string text = fmt::format(R"(
WORLD:
  TIME_STEP: 0.01
  CONTROL_PERIOD: {}
  SEED: 1
  N: {}
  SIDE: {}
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    {}
  AGENTS:
  - agent: b
    COUNT: N
    BEHAVIOR: unicycle
    CONTROLLER: beacon
    COMMUNICATION_AREA: circle(10)
    INITIAL: {{x: 'rand(0, SIDE)', y: 'rand(0, SIDE)', theta: 'rand(-pi, pi)'}}
    period: 0.1
    v: 1
    w: 0.1
    offset: {}
  COMMUNICATION:
)",
                                 control_period, agents, side, dynamics, offset);
  text += communication;
  return text;
}

const std::string range_only = "  - plugin: range\n";
const std::string range_drop_delay = R"(  - plugin: range
  - plugin: drop
    probability: 0.1
  - plugin: delay
    mean: 0.05
)";

// Issue 5: range, then line_of_sight over `walls` random walls in the square
// (ascari::bench::random_walls), then a lossy radio.
std::string range_los_radio(std::size_t walls, double side) {
  return R"(  - plugin: range
  - plugin: line_of_sight
  - plugin: radio
    exponent: 3.5
    shadowing: 6
    noise_floor: -80
    sensitivity: -85
)" + bench::random_walls(walls, side);
}

struct Rate {
  double rtf = 0;                // simulated seconds per wall second
  double deliveries_per_s = 0;   // per wall second
  double messages_per_s = 0;     // broadcasts per wall second
  double ns_per_delivery = 0;    // wall time of the steps / deliveries in them
  double us_per_step = 0;
  double deliveries_per_message = 0;
  double stolen_percent = 0;     // of the machine's CPU time while measuring (bench::stolen_percent)
};

// Whole broadcast periods (10 steps). Not inlined, so that a profiler can be told to count only
// the measured steps: valgrind --tool=callgrind --toggle-collect='*run_periods*' ...
[[gnu::noinline]] void run_periods(Engine& engine, int periods) {
  for (int k = 0; k < 10 * periods; ++k) engine.step();
}

// Runs whole broadcast periods after a warm-up of two periods until `seconds` of wall time
// have passed.
Rate measure(const std::string& text, unsigned threads, double seconds) {
  const WorldConfig world = parse_world(text, "beacons.yaml", {});
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  Engine engine(world, plugins, threads);
  for (int k = 0; k < 20; ++k) engine.step();  // warm-up, outside run_periods()
  const MessageStats& s = engine.message_stats();
  const std::uint64_t sent0 = s.sent, delivered0 = s.delivered;
  std::uint64_t steps = 0;
  const bench::CpuTimes cpu_before = bench::CpuTimes::now();
  const auto start = Clock::now();
  double elapsed = 0;
  while (elapsed < seconds) {
    run_periods(engine, 1);
    steps += 10;
    elapsed = since(start);
  }
  const bench::CpuTimes cpu_after = bench::CpuTimes::now();
  const auto sent = static_cast<double>(s.sent - sent0), delivered = static_cast<double>(s.delivered - delivered0);
  Rate r;
  r.rtf = static_cast<double>(steps) * world.time_step / elapsed;
  r.deliveries_per_s = delivered / elapsed;
  r.messages_per_s = sent / elapsed;
  r.ns_per_delivery = delivered > 0 ? elapsed * 1e9 / delivered : 0;
  r.us_per_step = elapsed * 1e6 / static_cast<double>(steps);
  r.deliveries_per_message = sent > 0 ? delivered / sent : 0;
  r.stolen_percent = bench::stolen_percent(cpu_before, cpu_after);
  return r;
}

// Figures of every run, in the order first printed, for the summary.
struct Figures {
  std::vector<std::string> order;
  std::map<std::string, std::vector<double>> values;
  std::map<std::string, std::string> format;  // fmt format of one value, with its unit

  void add(const std::string& name, double value, const std::string& fmt_with_unit) {
    if (!values.count(name)) {
      order.push_back(name);
      format[name] = fmt_with_unit;
    }
    values[name].push_back(value);
    fmt::print("{}: {}\n", name, fmt::format(fmt::runtime(fmt_with_unit), value));
    std::fflush(stdout);
  }
};

std::string median_range(std::vector<double> v, const std::string& f) {
  const double m = bench::sorted_median(v);
  if (v.size() == 1) return fmt::format(fmt::runtime(f), m);
  // The unit once, after the range: format the bounds without it.
  const std::string number = f.substr(0, f.find('}') + 1), unit = f.substr(f.find('}') + 1);
  return fmt::format(fmt::runtime(number), m) + " (" + fmt::format(fmt::runtime(number), v.front()) + "-" +
         fmt::format(fmt::runtime(number), v.back()) + ")" + unit;
}

void startup(Figures& f) {
  const std::string text = beacon_world(10000, 1000, spread, range_only);
  const auto t0 = Clock::now();
  const WorldConfig world = parse_world(text, "beacons.yaml", {});
  const auto t1 = Clock::now();
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  Engine engine(world, plugins, 1);
  const auto t2 = Clock::now();
  engine.step();
  const auto t3 = Clock::now();
  using S = std::chrono::duration<double>;
  f.add("startup 10000 beacons: config text to first step done (target <= 2 s)", S(t3 - t0).count(), "{:.3f} s");
  f.add("startup 10000 beacons: parse_world", S(t1 - t0).count(), "{:.3f} s");
  f.add("startup 10000 beacons: PluginLoader + Engine construction", S(t2 - t1).count(), "{:.3f} s");
  f.add("startup 10000 beacons: first step", S(t3 - t2).count(), "{:.4f} s");
}

// Control laws at the beacons' own rate, 10 Hz (CONTROL_PERIOD 0.1, TIME_STEP 0.01): the
// dynamics are integrated at every step, the control laws and the messages run every tenth.
// only_threads: just that thread count (for profiling).
void real_time_10hz(Figures& f, double seconds, unsigned only_threads = 0) {
  const std::string text = beacon_world(10000, 1000, none, range_only, 0.1);
  for (unsigned threads : {1u, 2u}) {
    if (only_threads != 0 && threads != only_threads) continue;
    const Rate r = measure(text, threads, seconds);
    const std::string name = fmt::format("10000 beacons, control at 10 Hz, {} thread{}", threads, threads == 1 ? "" : "s");
    f.add(name + ": real-time factor (target >= 10x)", r.rtf, "{:.2f}x");
    f.add(name + ": deliveries/s", r.deliveries_per_s / 1e6, "{:.3f} M/s");
    f.add(name + ": time per step", r.us_per_step, "{:.0f} us");
    f.add(name + ": CPU time stolen by the hypervisor", r.stolen_percent, "{:.0f}%");
  }
}

// only_offset: just that case, on only_threads threads (for profiling).
void real_time(Figures& f, double seconds, const std::string* only_offset = nullptr, unsigned only_threads = 0) {
  for (const std::string& offset : {spread, none, silent}) {
    if (only_offset && offset != *only_offset) continue;
    const std::string text = beacon_world(10000, 1000, offset, range_only);
    const char* which = offset == spread ? "offsets spread" : offset == none ? "all in one step" : "silent (reference: no messages)";
    for (unsigned threads : {1u, 2u}) {
      if (only_offset ? threads != only_threads : offset == silent && threads > 1) continue;
      const Rate r = measure(text, threads, seconds);
      const std::string name = fmt::format("10000 beacons, {}, {} thread{}", which, threads, threads == 1 ? "" : "s");
      if (offset == silent) {
        f.add(name + ": real-time factor", r.rtf, "{:.2f}x");
        f.add(name + ": time per step", r.us_per_step, "{:.0f} us");
        continue;
      }
      f.add(name + ": real-time factor (target >= 10x)", r.rtf, "{:.2f}x");
      f.add(name + ": deliveries/s", r.deliveries_per_s / 1e6, "{:.3f} M/s");
      f.add(name + ": broadcasts/s", r.messages_per_s / 1e3, "{:.1f} k/s");
      f.add(name + ": time per step", r.us_per_step, "{:.0f} us");
      f.add(name + ": deliveries per broadcast", r.deliveries_per_message, "{:.2f}");
      f.add(name + ": CPU time stolen by the hypervisor", r.stolen_percent, "{:.0f}%");
    }
  }
}

// The rtf world, offsets spread, with the unicycle as the bundled native plugin instead of the
// DYNAMIC_MAP: what a user who names `dynamics: unicycle` gets.
void real_time_native(Figures& f, double seconds) {
  const std::string text = beacon_world(10000, 1000, spread, range_only, 0.01, native_unicycle);
  for (unsigned threads : {1u, 2u}) {
    const Rate r = measure(text, threads, seconds);
    const std::string name = fmt::format("10000 beacons, offsets spread, native unicycle dynamics, {} thread{}", threads, threads == 1 ? "" : "s");
    f.add(name + ": real-time factor (target >= 10x)", r.rtf, "{:.2f}x");
    f.add(name + ": time per step", r.us_per_step, "{:.0f} us");
  }
}

// Issue 5: [range, line_of_sight over 200 walls, radio], offsets spread; with [range] alone in
// the same run for reference (not when only_threads, for profiling).
void line_of_sight_radio(Figures& f, double seconds, unsigned only_threads = 0) {
  const std::string text = beacon_world(10000, 1000, spread, range_los_radio(200, 1000));
  for (unsigned threads : {1u, 2u}) {
    if (only_threads && threads != only_threads) continue;
    const Rate r = measure(text, threads, seconds);
    const std::string name = fmt::format("10000 beacons, [range, line_of_sight 200 walls, radio], {} thread{}", threads,
                                         threads == 1 ? "" : "s");
    f.add(name + ": real-time factor (target >= 5x)", r.rtf, "{:.2f}x");
    f.add(name + ": deliveries/s", r.deliveries_per_s / 1e6, "{:.3f} M/s");
    f.add(name + ": time per step", r.us_per_step, "{:.0f} us");
    f.add(name + ": deliveries per broadcast", r.deliveries_per_message, "{:.2f}");
    f.add(name + ": CPU time stolen by the hypervisor", r.stolen_percent, "{:.0f}%");
    if (only_threads) continue;
    const Rate ref = measure(beacon_world(10000, 1000, spread, range_only), threads, seconds);
    const std::string ref_name = fmt::format("10000 beacons, [range] (reference for the above), {} thread{}", threads, threads == 1 ? "" : "s");
    f.add(ref_name + ": real-time factor", ref.rtf, "{:.2f}x");
    f.add(ref_name + ": time per step", ref.us_per_step, "{:.0f} us");
    f.add(ref_name + ": deliveries per broadcast", ref.deliveries_per_message, "{:.2f}");
  }
}

// only: 0 for every N and both chains, else just that N with [range] (or with the longer chain
// when only_chain). Besides the whole step
// per delivery, the messaging part alone: the step time minus that of the same world with
// silent beacons (measured once per N), per delivery.
void cost(Figures& f, double seconds, std::size_t only = 0, bool only_chain = false) {
  std::map<std::size_t, double> silent_us;  // per N: time per step without messages
  for (const auto& [chain, chain_name] : {std::pair{range_only, "[range]"}, std::pair{range_drop_delay, "[range, drop 0.1, delay 0.05]"}}) {
    if (only && (chain == range_only) == only_chain) continue;
    for (std::size_t n : {300, 1000, 3000, 10000}) {
      if (only && n != only) continue;
      const double side = 1000 * std::sqrt(static_cast<double>(n) / 10000);
      if (!silent_us.count(n)) {
        silent_us[n] = measure(beacon_world(n, side, silent, chain), 1, seconds).us_per_step;
        f.add(fmt::format("cost N={} ({:.0f} m side), silent beacons: time per step", n, side), silent_us[n], "{:.1f} us");
      }
      const Rate r = measure(beacon_world(n, side, spread, chain), 1, seconds);
      const std::string name = fmt::format("cost {} N={} ({:.0f} m side)", chain_name, n, side);
      const double deliveries_per_step = r.deliveries_per_s * r.us_per_step * 1e-6;
      f.add(name + ": wall time per delivery", r.ns_per_delivery, "{:.0f} ns");
      f.add(name + ": messaging time per delivery (minus silent)", (r.us_per_step - silent_us[n]) * 1e3 / deliveries_per_step, "{:.0f} ns");
      f.add(name + ": deliveries per broadcast", r.deliveries_per_message, "{:.2f}");
      f.add(name + ": real-time factor", r.rtf, "{:.1f}x");
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 2.0;
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 1;
  const std::string parts = argc > 3 ? argv[3] : "rtf,startup,cost";
  Figures f;
  // Every part, in the order a run makes them: start-up first, while no plugin of the run has
  // been loaded yet.
  std::vector<std::pair<std::string, std::function<void()>>> table = {
      {"startup", [&] { startup(f); }},
      {"rtf", [&] { real_time(f, seconds); }},
      {"10hz", [&] { real_time_10hz(f, seconds); }},
      {"native", [&] { real_time_native(f, seconds); }},
      {"cost", [&] { cost(f, seconds); }},
      {"los", [&] { line_of_sight_radio(f, seconds); }}};
  for (unsigned threads : {1u, 2u}) {
    table.emplace_back(fmt::format("spread{}", threads), [&, threads] { real_time(f, seconds, &spread, threads); });
    table.emplace_back(fmt::format("sync{}", threads), [&, threads] { real_time(f, seconds, &none, threads); });
    table.emplace_back(fmt::format("silent{}", threads), [&, threads] { real_time(f, seconds, &silent, threads); });
    table.emplace_back(fmt::format("los{}", threads), [&, threads] { line_of_sight_radio(f, seconds, threads); });
    table.emplace_back(fmt::format("10hz{}", threads), [&, threads] { real_time_10hz(f, seconds, threads); });
  }
  for (std::size_t n : {300, 1000, 3000, 10000}) {
    table.emplace_back(fmt::format("cost:{}", n), [&, n] { cost(f, seconds, n, false); });
    table.emplace_back(fmt::format("chain:{}", n), [&, n] { cost(f, seconds, n, true); });
  }
  std::set<std::string> asked;
  std::stringstream list(parts);
  for (std::string part; std::getline(list, part, ',');) {
    if (std::none_of(table.begin(), table.end(), [&](const auto& entry) { return entry.first == part; })) {
      std::vector<std::string> names;
      for (const auto& entry : table) names.push_back(entry.first);
      fmt::print(stderr, "bench_beacons: unknown part '{}' (parts: {})\n", part, fmt::join(names, ", "));
      return 2;
    }
    asked.insert(part);
  }
  if (asked.count("rtf")) asked.insert("10hz");  // rtf includes it
  const bool wait = std::getenv("BENCH_WAIT_IDLE") && std::string(std::getenv("BENCH_WAIT_IDLE")) == "1";
  for (int run = 1; run <= runs; ++run) {
    if (wait) bench::wait_idle("bench_beacons");
    if (runs > 1) fmt::print("run {}\n", run);
    // What a cache miss costs in this run: the figures below depend on it as much as on the code.
    f.add("machine: ns per dependent load over 8 MiB at random (~20: in the last-level cache; 100+: not)", bench::memory_latency_ns(8),
          "{:.0f} ns");
    for (const auto& [name, make] : table)
      if (asked.count(name)) make();
  }
  if (runs > 1) {
    fmt::print("\nmedians over {} runs (min-max):\n", runs);
    for (const std::string& name : f.order) fmt::print("{}: {}\n", name, median_range(f.values[name], f.format[name]));
  }
}

// Whole-engine figures, printed one per line:
//   paper scenario: 30 unicycles, TIME_STEP 0.001, go_to_goal every step, --threads 1 (RTF)
//   1,000 agents at 1 and 2 threads (agent-steps/s)
//   10,000 agents: resident memory after loading and after running
//   the ground truth (closest approach, collisions) per step, 10,000 agents on a ring and
//   10,000 spread at random over a square
// Usage: bench_engine [seconds per measurement, default 2]
#include "engine.hpp"
#include "scenario.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <string>

namespace {

using namespace ascari;
using Clock = std::chrono::steady_clock;

double resident_mib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}

struct Figure {
  double steps_per_second;
  double agent_steps_per_second;
  double rtf;
};

Figure measure(std::size_t agents, bool native, unsigned threads, double seconds) {
  const WorldConfig world = parse_world(bench::ring_world(agents, native), "ring.yaml", {});
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  Engine engine(world, plugins, threads);
  for (int k = 0; k < 200; ++k) engine.step();  // warm up
  const auto start = Clock::now();
  std::uint64_t steps = 0;
  double elapsed = 0;
  while (elapsed < seconds) {
    for (int k = 0; k < 100; ++k) engine.step();
    steps += 100;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  }
  const double rate = static_cast<double>(steps) / elapsed;
  return {rate, rate * static_cast<double>(agents), rate * world.time_step};
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 2.0;
  for (bool native : {false, true}) {
    const char* dynamics = native ? "native plugin" : "expression map";
    const Figure paper = measure(30, native, 1, seconds);
    fmt::print("paper scenario, 30 agents, {}, 1 thread: {:.0f} steps/s, {:.1f}x real time, {:.2f} M agent-steps/s\n", dynamics,
               paper.steps_per_second, paper.rtf, paper.agent_steps_per_second / 1e6);
    for (unsigned threads : {1u, 2u}) {
      const Figure big = measure(1000, native, threads, seconds);
      fmt::print("1000 agents, {}, {} thread{}: {:.2f} M agent-steps/s ({:.1f} ns per agent-step)\n", dynamics, threads,
                 threads == 1 ? "" : "s", big.agent_steps_per_second / 1e6, 1e9 / big.agent_steps_per_second);
    }
  }
  for (const bool square : {false, true}) {
    // On a ring of 50 m the agents are 3 cm apart, many of them close in x; at random in a
    // square of 1 km they are far apart. Both as after 20 steps, the order by x already known.
    WorldConfig world = parse_world(bench::ring_world(10000, false), "ring.yaml", {});
    world.collision_distance = 0.01;
    PluginLoader plugins({ASCARI_PLUGIN_DIR});
    Engine engine(world, plugins, 1);
    for (int k = 0; k < 20; ++k) engine.step();
    StateDatabase& db = engine.database();
    std::uint64_t seed = 1;
    if (square)
      for (std::size_t i = 0; i < db.size(); ++i) {
        seed = seed * 6364136223846793005ull + 1442695040888963407ull;
        db.state(i)[0] = static_cast<double>(seed >> 40) / (1 << 24) * 1000;
        db.state(i)[1] = static_cast<double>((seed >> 16) & 0xffffff) / (1 << 24) * 1000;
      }
    GroundTruth truth(db, world.collision_distance);
    truth.update(db);
    const auto start = Clock::now();
    int updates = 0;
    for (; std::chrono::duration<double>(Clock::now() - start).count() < seconds / 4; ++updates) truth.update(db);
    const double per_update = std::chrono::duration<double>(Clock::now() - start).count() / updates;
    fmt::print("ground truth, 10000 agents {}: {:.1f} us per step\n", square ? "at random in a square of 1 km" : "on a ring of 50 m",
               per_update * 1e6);
  }
  {
    const double before = resident_mib();
    const WorldConfig world = parse_world(bench::ring_world(10000, false), "ring.yaml", {});
    PluginLoader plugins({ASCARI_PLUGIN_DIR});
    const auto start = Clock::now();
    Engine engine(world, plugins, 1);
    const double loaded = resident_mib();
    for (int k = 0; k < 100; ++k) engine.step();
    fmt::print("10000 agents: resident {:.1f} MiB after loading, {:.1f} MiB after 100 steps (process baseline {:.1f} MiB); "
               "engine start-up {:.3f} s\n",
               loaded, resident_mib(), before, std::chrono::duration<double>(Clock::now() - start).count());
  }
}

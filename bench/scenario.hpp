// The benchmark worlds, as config text: N unicycles on a ring driving to goals across it, and
// random walls for the channel benchmarks.
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

namespace ascari::bench {

// `count` walls in a square of `side` metres: centre uniform, direction uniform, length
// side / 20; the same for a given (count, side), from splitmix64 so that the layout does not
// depend on the standard library. As OBSTACLES text indented for WORLD ("" for none).
inline std::string random_walls(std::size_t count, double side) {
  if (count == 0) return "";
  std::uint64_t state = 0x5eed0000 + count;
  auto uniform = [&] {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  std::string text = "  OBSTACLES:\n";
  const double half = side / 40;
  for (std::size_t k = 0; k < count; ++k) {
    const double cx = side * uniform(), cy = side * uniform(), a = 2 * std::numbers::pi * uniform();
    const double dx = half * std::cos(a), dy = half * std::sin(a);
    text += fmt::format("  - {{wall: [[{:.3f}, {:.3f}], [{:.3f}, {:.3f}]]}}\n", cx - dx, cy - dy, cx + dx, cy + dy);
  }
  return text;
}

inline std::string ring_world(std::size_t agents, bool native_dynamics, bool with_controller = true) {
  std::string text = R"(
WORLD:
  TIME_STEP: 0.001
  SEED: 1
  R: 50
  N: )" + std::to_string(agents) +
                     R"(
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
)";
  text += native_dynamics ? "    dynamics: unicycle\n" : "    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}\n";
  text += R"(
  AGENTS:
  - agent: robot
    COUNT: )" + std::to_string(agents) +
          R"(
    BEHAVIOR: unicycle
    INITIAL: {x: 'R*cos(2*pi*i/N)', y: 'R*sin(2*pi*i/N)', theta: 'rand(-pi, pi)'}
    goal: ['-R*cos(2*pi*i/N)', '-R*sin(2*pi*i/N)']
)";
  if (with_controller) text += "    CONTROLLER: go_to_goal\n";
  return text;
}

}  // namespace ascari::bench

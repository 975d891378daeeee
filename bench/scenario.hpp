// The benchmark worlds, as config text: N unicycles on a ring driving to goals across it.
#pragma once

#include <string>

namespace ascari::bench {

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

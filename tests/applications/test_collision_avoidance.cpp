// The bundled collision_avoidance control law: unicycles crossing each other's paths keep
// their distance, on the true states, with ideal and with lossy communication, and still get
// where they go.
#include "engine.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace ascari;

namespace {

struct Crossing {
  double closest = 1e9;   // over every pair and step
  double worst_goal = 0;  // the farthest any agent ended from its goal
};

// Agents at `starts`, each going to the point opposite through the origin.
Crossing cross(int agents, double radius, const std::string& communication, double duration) {
  const std::string yaml = R"(
WORLD:
  TIME_STEP: 0.01
  CONTROL_PERIOD: 0.05
  SEED: 2
  N: )" + std::to_string(agents) + R"(
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: a
    COUNT: N
    BEHAVIOR: unicycle
    CONTROLLER: collision_avoidance
    COMMUNICATION_AREA: circle(6)
    INITIAL: {x: ')" + std::to_string(radius) + R"(*cos(2*pi*i/N)', y: ')" + std::to_string(radius) + R"(*sin(2*pi*i/N)', theta: 'pi + 2*pi*i/N'}
    goal: [')" + std::to_string(-radius) + R"(*cos(2*pi*i/N)', ')" + std::to_string(-radius) + R"(*sin(2*pi*i/N)']
    v_max: 0.6
  COMMUNICATION:
)" + communication;
  const WorldConfig world = parse_world(yaml, "crossing.yaml", {});
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  Engine engine(world, plugins, 1);
  Crossing out;
  const StateDatabase& db = engine.database();
  while (db.time() < duration) {
    engine.step();
    for (std::size_t a = 0; a < db.size(); ++a)
      for (std::size_t b = a + 1; b < db.size(); ++b)
        out.closest = std::min(out.closest, std::hypot(db.state(a)[0] - db.state(b)[0], db.state(a)[1] - db.state(b)[1]));
  }
  for (std::size_t a = 0; a < db.size(); ++a) {
    const double angle = 2 * M_PI * static_cast<double>(a) / agents;
    out.worst_goal = std::max(out.worst_goal, std::hypot(db.state(a)[0] + radius * std::cos(angle), db.state(a)[1] + radius * std::sin(angle)));
  }
  return out;
}

}  // namespace

TEST(CollisionAvoidance, TwoHeadOnPassEachOther) {
  const Crossing c = cross(2, 5, "  - plugin: range\n", 40);
  EXPECT_GT(c.closest, 0.5);
  EXPECT_LT(c.worst_goal, 0.2);
}

TEST(CollisionAvoidance, SixCrossingInTheMiddleKeepTheSafetyDistance) {
  const Crossing c = cross(6, 5, "  - plugin: range\n", 60);
  EXPECT_GT(c.closest, 0.5);
  EXPECT_LT(c.worst_goal, 0.2) << "and all arrive";
}

TEST(CollisionAvoidance, LossesMakeThemWaitNotCollide) {
  const Crossing c = cross(6, 5, "  - plugin: range\n  - plugin: drop\n    probability: 0.4\n", 90);
  EXPECT_GT(c.closest, 0.5);
  EXPECT_LT(c.worst_goal, 0.5);
}

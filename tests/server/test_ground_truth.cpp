// The ground-truth metrics on the true states: the closest approach and the collisions that
// the sweep along x finds are those a brute-force look at every pair at every step finds, on
// one thread, beside the channel phase on several, and spread over them between control steps.
#include "engine.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <utility>

using namespace ascari;

namespace {

// Unicycles circling at random: they cross each other's paths again and again.
WorldConfig circling(int agents, const std::string& extra) {
  return parse_world(R"(
WORLD:
  TIME_STEP: 0.05
  SEED: 11
)" + extra + R"(
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: '0.8*cos(theta)', y: '0.8*sin(theta)', theta: 'w'}
  - name: marker
    states: [level]
    control_commands: []
    DYNAMIC_MAP: {level: '1'}
  AGENTS:
  - agent: u
    COUNT: )" + std::to_string(agents) + R"(
    BEHAVIOR: unicycle
    INITIAL: {x: 'rand(0, 6)', y: 'rand(0, 6)', theta: 'rand(-3, 3)'}
  - agent: m
    BEHAVIOR: marker
    INITIAL: {level: 0}
)",
                     "circling.yaml", {});
}

struct BruteForce {
  double min_distance = INFINITY;
  std::uint64_t collisions = 0;
  std::set<std::pair<std::size_t, std::size_t>> in_contact;

  void look(const StateDatabase& db, double contact) {
    std::set<std::pair<std::size_t, std::size_t>> now;
    for (std::size_t a = 0; a < db.size(); ++a)
      for (std::size_t b = a + 1; b < db.size(); ++b) {
        if (db.state(a).size() < 2 || db.state(b).size() < 2) continue;
        const double d = std::hypot(db.state(a)[0] - db.state(b)[0], db.state(a)[1] - db.state(b)[1]);
        min_distance = std::min(min_distance, d);
        if (d < contact) now.insert({a, b});
      }
    for (const auto& pair : now) collisions += in_contact.count(pair) == 0;
    in_contact = std::move(now);
  }
};

// Runs the circling world for 400 steps on `threads` threads, each agent with a turn rate of its
// own changing over time (paths cross), and checks every step by brute force: the engine's
// ground truth, which must agree with the brute force's.
GroundTruthStats circle_and_check(const WorldConfig& world, unsigned threads, BruteForce& brute) {
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  Engine engine(world, plugins, threads);
  StateDatabase& db = engine.database();
  for (int k = 0; k < 400; ++k) {
    for (std::size_t i = 0; i + 1 < db.size(); ++i) db.command(i)[1] = std::sin(0.01 * k * static_cast<double>(i + 1));
    engine.step();
    brute.look(db, 0.25);
  }
  const GroundTruthStats g = engine.ground_truth();
  EXPECT_DOUBLE_EQ(g.min_distance, brute.min_distance) << threads << " threads";
  EXPECT_EQ(g.collisions, brute.collisions) << threads << " threads";
  return g;
}

}  // namespace

// On several threads the ground truth is updated beside the channel phase.
class GroundTruthOnThreads : public ::testing::TestWithParam<unsigned> {};

TEST_P(GroundTruthOnThreads, ClosestApproachAndCollisionsAsEveryPairAtEveryStepSays) {
  BruteForce brute;
  const GroundTruthStats g = circle_and_check(circling(60, "  COLLISION_DISTANCE: 0.25\n"), GetParam(), brute);
  EXPECT_GT(brute.collisions, 3u) << "the scenario must have collisions to count";
  EXPECT_EQ(g.min_distance_pair[0].substr(0, 2), "u_");
  EXPECT_GT(g.first_collision_time, 0);
}

INSTANTIATE_TEST_SUITE_P(Threads, GroundTruthOnThreads, ::testing::Values(1u, 3u));

// Between control steps the ground truth has the threads to itself: its positions and its
// pairs, in blocks, spread over them. The same closest pair (at the same time) and the same
// collisions as brute force, and as one thread.
TEST(GroundTruth, SpreadBetweenControlStepsAsOnOneThread) {
  const WorldConfig world = circling(60, "  COLLISION_DISTANCE: 0.25\n  CONTROL_PERIOD: 0.25\n");
  ASSERT_EQ(world.control_every, 5u);
  BruteForce brute_one, brute_three;
  const GroundTruthStats one = circle_and_check(world, 1, brute_one), three = circle_and_check(world, 3, brute_three);
  EXPECT_GT(one.collisions, 3u) << "the scenario must have collisions to count";
  EXPECT_EQ(three.min_distance, one.min_distance);
  EXPECT_EQ(three.min_distance_time, one.min_distance_time);
  EXPECT_EQ(three.min_distance_pair[0], one.min_distance_pair[0]);
  EXPECT_EQ(three.min_distance_pair[1], one.min_distance_pair[1]);
  EXPECT_EQ(three.collisions, one.collisions);
  EXPECT_EQ(three.first_collision_time, one.first_collision_time);
}

TEST(GroundTruth, APairStayingInContactIsOneCollision) {
  const WorldConfig world = parse_world(R"(
WORLD:
  TIME_STEP: 0.1
  COLLISION_DISTANCE: 1
  BEHAVIORS:
  - name: point
    states: [x, y]
    control_commands: [vx]
    DYNAMIC_MAP: {x: 'vx', y: '0'}
  AGENTS:
  - agent: still
    BEHAVIOR: point
    INITIAL: {x: 0, y: 0}
  - agent: mover
    BEHAVIOR: point
    INITIAL: {x: 3, y: 0.5}
)",
                                        "contact.yaml", {});
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  Engine engine(world, plugins, 1);
  // In at x < 0.866 (distance < 1), through, out on the other side, and back in again.
  engine.database().command(1)[0] = -1;
  for (int k = 0; k < 60; ++k) engine.step();  // x from 3 to -3: one contact
  EXPECT_EQ(engine.ground_truth().collisions, 1u);
  EXPECT_NEAR(engine.ground_truth().min_distance, 0.5, 1e-9);
  engine.database().command(1)[0] = 1;
  for (int k = 0; k < 30; ++k) engine.step();  // back to x = 0: a second contact
  EXPECT_EQ(engine.ground_truth().collisions, 2u);
}

TEST(GroundTruth, WithoutACollisionDistanceOnlyTheClosestApproachIsKept) {
  const WorldConfig world = circling(5, "");
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  Engine engine(world, plugins, 1);
  for (int k = 0; k < 10; ++k) engine.step();
  EXPECT_TRUE(std::isfinite(engine.ground_truth().min_distance));
  EXPECT_FALSE(engine.ground_truth().collision_distance);
  EXPECT_EQ(engine.ground_truth().collisions, 0u);
}

TEST(GroundTruth, ABadCollisionDistanceIsRefusedAtItsPlace) {
  try {
    circling(3, "  COLLISION_DISTANCE: -1\n");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "circling.yaml:5:23: COLLISION_DISTANCE: expected a positive distance in metres, got -1");
  }
}

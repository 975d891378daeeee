// World plugins (WORLD_PLUGINS) in the real engine, with a test plugin: they hear every
// agent's messages on their topics whatever the channel does, publish to all agents or to
// those named past the channel, one control step later, as in the docs; their drawings and
// metrics are kept; failures and bad configs name the plugin and the place; and agents in
// processes see what agents in threads see.
#include "engine.hpp"
#include "process.hpp"
#include "simulation_run.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <string>

using namespace ascari;

namespace {

// Three chatters 10 m apart, moving along x at 1 m/s, whose areas (1 m) reach nobody.
std::string chatters(const std::string& world_plugins) {
  return R"(
WORLD:
  TIME_STEP: 0.01
  SEED: 1
  BEHAVIORS:
  - name: talker
    states: [x, y]
    control_commands: [heard, lag, order_ok, echo_heard, echo_lag, echo_sender, echo_x]
    DYNAMIC_MAP: {x: '1', y: '0'}
  AGENTS:
  - agent: a
    COUNT: 3
    BEHAVIOR: talker
    CONTROLLER: )" ASCARI_TEST_PLUGIN_DIR R"(/chatter_law.so
    COMMUNICATION_AREA: circle(1)
    INITIAL: {x: '10*i', y: 0}
  COMMUNICATION:
  - plugin: range
)" + world_plugins;
}

const std::string echo = "  WORLD_PLUGINS:\n  - plugin: " ASCARI_TEST_PLUGIN_DIR "/echo_world.so\n";
enum Command { heard, lag, order_ok, echo_heard, echo_lag, echo_sender, echo_x };

struct Simulation {
  WorldConfig world;
  PluginLoader plugins{{ASCARI_TEST_PLUGIN_DIR, ASCARI_PLUGIN_DIR}};
  std::unique_ptr<Engine> engine;
  explicit Simulation(const std::string& yaml) : world(parse_world(yaml, "world.yaml", {})), engine(std::make_unique<Engine>(world, plugins, 1)) {}
  double command(std::size_t agent, Command c) const { return engine->database().command(agent)[c]; }
};

}  // namespace

TEST(WorldPlugins, HearEveryAgentAndPublishToAllOneControlStepLater) {
  Simulation r(chatters(echo));
  for (int k = 0; k < 20; ++k) r.engine->step();
  // Out of each other's range, the agents hear no chat; the world hears all: 3 per step, from
  // step 0 to step 18 at its update of step 19.
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.command(i, heard), 0);
    EXPECT_EQ(r.command(i, echo_heard), 19) << "the echoes of steps 0..18";
    EXPECT_EQ(r.command(i, echo_lag), 1) << "readable at the next control step";
    EXPECT_EQ(r.command(i, echo_sender), 3) << "N + 0";
    EXPECT_NEAR(r.command(i, echo_x), 0.18, 1e-12) << "the first agent's true x at step 18";
  }
  const WorldPluginHost& world = *r.engine->world_plugins().at(0);
  ASSERT_EQ(world.metrics().values().size(), 1u);
  EXPECT_EQ(world.metrics().values()[0].second, 3 * 19);
  const Drawings* drawings = r.engine->drawings(3);
  ASSERT_NE(drawings, nullptr);
  ASSERT_EQ(drawings->layers().size(), 1u);
  EXPECT_NEAR(drawings->layers()[0].shapes().at(0).points.at(0).x, 0.19, 1e-12);
  EXPECT_EQ(r.engine->message_stats().world_sent, 20u);
  EXPECT_EQ(r.engine->message_stats().world_delivered, 3u * 19);
  EXPECT_EQ(r.engine->message_stats().delivered, 0u) << "world messages are not agent messages";
}

TEST(WorldPlugins, PublishToTheAgentsNamedAndHearDirectedMessages) {
  std::string yaml = chatters(echo + "    to: [a_1]\n");
  // The agents talk to the world by name: the router must not take it for an agent.
  const std::string to_world = "    COMMUNICATION_AREA: circle(1)\n    to: [world/echo_world]\n";
  yaml.replace(yaml.find("    COMMUNICATION_AREA: circle(1)\n"), std::string("    COMMUNICATION_AREA: circle(1)\n").size(), to_world);
  Simulation r(yaml);
  for (int k = 0; k < 10; ++k) r.engine->step();
  EXPECT_EQ(r.command(0, echo_heard), 0);
  EXPECT_EQ(r.command(1, echo_heard), 9);
  EXPECT_EQ(r.command(2, echo_heard), 0);
  EXPECT_EQ(r.engine->world_plugins()[0]->metrics().values()[0].second, 3 * 9);
  EXPECT_EQ(r.engine->message_stats().dropped, 0u);
}

TEST(WorldPlugins, AFailureNamesThePluginAndTheStep) {
  Simulation r(chatters(echo + "    fail_at_step: 5\n"));
  for (int k = 0; k < 5; ++k) r.engine->step();
  try {
    r.engine->step();
    FAIL() << "no error";
  } catch (const WorldPluginError& e) {
    EXPECT_EQ(std::string(e.what()), "world plugin 'echo_world', step 5: failed in update: asked to fail");
  }
}

TEST(WorldPlugins, BadEntriesAreRefusedAtTheirPlace) {
  PluginLoader plugins{{ASCARI_TEST_PLUGIN_DIR, ASCARI_PLUGIN_DIR}};
  const auto error_of = [&](const std::string& world_plugins) {
    try {
      const WorldConfig world = parse_world(chatters(world_plugins), "world.yaml", {});
      Engine engine(world, plugins, 1);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error_of("  WORLD_PLUGINS:\n  - plugin: no_such_world\n").rfind("world.yaml:20:13: WORLD_PLUGINS: 'no_such_world': ", 0), 0u)
      << error_of("  WORLD_PLUGINS:\n  - plugin: no_such_world\n");
  EXPECT_NE(error_of("  WORLD_PLUGINS:\n  - plugin: range\n").find("is a channel plugin, not a world plugin"), std::string::npos)
      << error_of("  WORLD_PLUGINS:\n  - plugin: range\n");
  EXPECT_EQ(error_of("  WORLD_PLUGINS: echo\n"), "world.yaml:19:18: WORLD_PLUGINS: expected a list of world plugins (- plugin: NAME, then its "
                                                 "parameters), got 'echo'");
  EXPECT_EQ(error_of("  WORLD_PLUGINS:\n  - plugin: " + std::string(ASCARI_TEST_PLUGIN_DIR) + "/echo_world.so\n  - plugin: " +
                     ASCARI_TEST_PLUGIN_DIR + "/echo_world.so\n")
                .find("WORLD_PLUGINS: '"),
            std::string("world.yaml:21:13: ").size());
}

TEST(WorldPlugins, AgentsInProcessesSeeWhatAgentsInThreadsSee) {
  const std::string config = test::temp_path("world-plugins.yaml");
  std::ofstream(config) << chatters(echo + "  DURATION: 0.5\n");
  const std::string threads = test::temp_path("world-threads.csv"), processes = test::temp_path("world-processes.csv");
  const std::string stats = test::temp_path("world-stats.json");
  const test::ProcessResult t = test::run({ASCARI_BIN_DIR "/ascari-server", config, "--quiet", "--record", threads, "--stats", stats});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const test::ProcessResult p =
      test::run({ASCARI_BIN_DIR "/ascari-launch", config, "--quiet", "--record", processes, "--process-agents", "a_0,a_2"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_EQ(test::read_file(threads), test::read_file(processes));
  const nlohmann::json j = nlohmann::json::parse(test::read_file(stats));
  EXPECT_EQ(j["metrics"]["echo_world.chats_heard"], 3 * 49);
  EXPECT_EQ(j["world_messages"]["sent"], 50);
  EXPECT_EQ(j["world_metrics"][0]["plugin"], "echo_world");
}

// Control laws read the world's obstacles as a map, wherever they run; viewers are told them.
TEST(WorldMap, ControlLawsSeeTheObstaclesOfTheConfig) {
  Simulation r(chatters("  OBSTACLES:\n  - polygon: [[1, 1], [2, 1], [2, 2]]\n  - wall: [[0, 5], ['2*2', 5]]\n"));
  const std::vector<Obstacle>& map = r.engine->control_law(1)->obstacles();
  ASSERT_EQ(map.size(), 2u);
  EXPECT_TRUE(map[0].closed);
  EXPECT_EQ(map[0].points, (std::vector<Point>{{1, 1}, {2, 1}, {2, 2}}));
  EXPECT_FALSE(map[1].closed);
  EXPECT_EQ(map[1].points, (std::vector<Point>{{0, 5}, {4, 5}}));
}

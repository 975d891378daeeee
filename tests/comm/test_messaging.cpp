// Messages through the whole engine: delivery timing, addressing, ordering, statistics and
// type safety, with agents as threads and as processes.
#include "engine.hpp"
#include "process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <thread>

using namespace ascari;

namespace {

enum Command { v, w, heard, lag, order_ok };

std::string chat_world(const std::string& agents, const std::string& settings = "") {
  return "WORLD:\n  TIME_STEP: 0.01\n" + settings + R"(
  BEHAVIORS:
  - name: talker
    states: [x, y, theta]
    control_commands: [v, w, heard, lag, order_ok]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
)" + agents;
}

std::string talker(const std::string& name, const std::string& extra = "") {
  return "  - {agent: " + name + ", BEHAVIOR: talker, CONTROLLER: chatter_law, INITIAL: {x: 0, y: 0, theta: 0}" + extra + "}\n";
}

struct World {
  WorldConfig world;
  PluginLoader plugins{{ASCARI_TEST_PLUGIN_DIR, ASCARI_PLUGIN_DIR}};
  std::unique_ptr<Engine> engine;
  explicit World(const std::string& yaml, unsigned threads = 1) : world(parse_world(yaml, "chat.yaml", {})) {
    engine = std::make_unique<Engine>(world, plugins, threads);
  }
  void steps(int n) {
    for (int k = 0; k < n; ++k) engine->step();
  }
  double command(std::size_t agent, Command c) const { return engine->database().command(agent)[c]; }
};

}  // namespace

TEST(Messaging, ABroadcastIsReadableAtTheNextControlStepByEveryoneElse) {
  World run(chat_world(talker("a") + talker("b") + talker("c")));
  run.steps(10);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(run.command(i, heard), 2 * 9) << i;  // sent at steps 0..8 by the two others
    EXPECT_EQ(run.command(i, lag), 1) << i;
    EXPECT_EQ(run.command(i, order_ok), 1) << i;
  }
  const MessageStats& s = run.engine->message_stats();
  EXPECT_EQ(s.sent, 30u);
  EXPECT_EQ(s.delivered, 54u);
  EXPECT_EQ(s.in_flight, 6u);
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(s.delivered + s.dropped + s.in_flight, 30u * 2);
  EXPECT_EQ(s.delay_steps.at(1), 54u);
  EXPECT_EQ(s.agents[0].sent, 10u);
  EXPECT_EQ(s.agents[1].received, 18u);
}

TEST(Messaging, WithALongerControlPeriodMessagesWaitForTheNextControlStep) {
  World run(chat_world(talker("a") + talker("b"), "  CONTROL_PERIOD: 0.05\n"));
  run.steps(5 * 4);  // control steps 0, 5, 10, 15
  EXPECT_EQ(run.command(0, heard), 3);
  EXPECT_EQ(run.command(0, lag), 5);
  EXPECT_EQ(run.engine->message_stats().delay_steps.at(5), 6u);
}

TEST(Messaging, OneToOneAndOneToN) {
  World run(chat_world(talker("a", ", to: [c]") + talker("b", ", to: [a, c]") + talker("c", ", silent: true")));
  run.steps(6);
  EXPECT_EQ(run.command(0, heard), 5);   // from b
  EXPECT_EQ(run.command(1, heard), 0);   // nobody writes to b
  EXPECT_EQ(run.command(2, heard), 10);  // from a and b
  EXPECT_EQ(run.engine->message_stats().sent, 12u);
}

TEST(Messaging, TopicsSeparateConversations) {
  World run(chat_world(talker("a", ", topic: red") + talker("b", ", topic: red") + talker("c", ", topic: blue")));
  run.steps(4);
  EXPECT_EQ(run.command(0, heard), 3);
  EXPECT_EQ(run.command(2, heard), 0);
  // c's messages still reached a and b (they have no receiver on "blue"): deliveries, not drops.
  EXPECT_EQ(run.engine->message_stats().dropped, 0u);
}

TEST(Messaging, AReceiverOfAnotherTypeStopsTheRunNamingBothTypes) {
  World run(chat_world(talker("a") + "  - {agent: z, BEHAVIOR: talker, CONTROLLER: other_type_law, INITIAL: {x: 0, y: 0, theta: 0}}\n"));
  run.engine->step();
  try {
    run.engine->step();
    FAIL();
  } catch (const ControlLawError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("agent 'z', step 1: control law failed in control: topic 'chat': a message from 'a' has type '"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("Chat', but agent 'z' receives '"), std::string::npos) << what;
    EXPECT_NE(what.find("NotChat'"), std::string::npos) << what;
  }
}

TEST(Messaging, SameResultsWithAnyThreadCount) {
  std::string agents;
  for (int i = 0; i < 40; ++i) agents += talker("t" + std::to_string(i), i % 3 ? "" : ", to: [t1, t2]");
  World one(chat_world(agents), 1), two(chat_world(agents), 2);
  one.steps(30);
  two.steps(30);
  for (std::size_t i = 0; i < 40; ++i) {
    EXPECT_EQ(one.command(i, heard), two.command(i, heard));
    EXPECT_EQ(one.command(i, lag), two.command(i, lag));
  }
  EXPECT_EQ(one.engine->message_stats().delivered, two.engine->message_stats().delivered);
}

TEST(Messaging, ProcessesExchangeMessagesLikeThreadsThroughALossyChannel) {
  const std::string config = test::temp_path("chat-processes.yaml");
  std::ofstream(config) << chat_world("  - agent: t\n    COUNT: 6\n    BEHAVIOR: talker\n    CONTROLLER: " ASCARI_TEST_PLUGIN_DIR
                                      "/chatter_law.so\n    INITIAL: {x: 0, y: 0, theta: 0}\n",
                                      "  DURATION: 1\n  RECORD_PERIOD: 0.01\n  COMMUNICATION:\n  - plugin: drop\n    probability: 0.3\n"
                                      "  - plugin: delay\n    mean: 0.03\n    jitter: 0.02\n");
  const std::string server = ASCARI_BIN_DIR "/ascari-server";
  const std::string threads_stats = test::temp_path("chat-threads.json"), processes_stats = test::temp_path("chat-processes.json");
  ASSERT_EQ(test::run({server, config, "--quiet", "--stats", threads_stats}).exit_code, 0);
  const std::string port_file = test::temp_path("chat-port");
  test::Process p({server, config, "--quiet", "--stats", processes_stats, "--port", "0", "--port-file", port_file,
                   "--process-agents", "t_1,t_2,t_4"});
  std::string port;
  for (int k = 0; k < 500 && port.empty(); ++k) {
    std::ifstream(port_file) >> port;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  test::Process a({ASCARI_BIN_DIR "/ascari-agent", config, "--agent", "t_1", "--server", "127.0.0.1:" + port});
  test::Process b({ASCARI_BIN_DIR "/ascari-agent", config, "--agent", "t_2,t_4", "--server", "127.0.0.1:" + port});
  EXPECT_EQ(p.wait().exit_code, 0);
  EXPECT_EQ(a.wait().exit_code, 0);
  EXPECT_EQ(b.wait().exit_code, 0);
  auto threads = nlohmann::json::parse(test::read_file(threads_stats));
  auto processes = nlohmann::json::parse(test::read_file(processes_stats));
  EXPECT_EQ(threads["messages_sent"], 600);
  EXPECT_EQ(threads["messages_delivered"].get<int>() + threads["messages_dropped"].get<int>() + threads["messages_in_flight"].get<int>(),
            600 * 5);
  EXPECT_GT(threads["messages_dropped"], 600 * 5 * 0.2);
  for (const char* key : {"messages_sent", "messages_delivered", "messages_dropped", "messages_in_flight", "bytes_delivered",
                          "agent_messages", "channel_stages", "message_delay"})
    EXPECT_EQ(threads[key], processes[key]) << key;
}

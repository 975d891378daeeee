// COMMUNICATION per topic, stages that change other stages' parameters during a run (schedule's
// `set`), and a stage that fails mid-run: whole runs of beacons in the engine.
#include "engine.hpp"
#include "trace_writer.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace ascari;

namespace {

PluginLoader plugins() { return PluginLoader({ASCARI_TEST_PLUGIN_DIR, ASCARI_PLUGIN_DIR}); }

// Two teams of static beacons close together, everyone in reach of everyone: team a sends on
// topic `telemetry`, team b on the beacon's default topic `beacon`; a broadcast every 0.05 s.
std::string teams(const std::string& communication, int count = 3) {
  return R"(
WORLD:
  TIME_STEP: 0.01
  SEED: 5
  BEHAVIORS:
  - name: bot
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - {agent: a, COUNT: )" + std::to_string(count) + R"(, BEHAVIOR: bot, CONTROLLER: beacon, INITIAL: {x: 'i', y: 0, theta: 0}, period: 0.05, topic: telemetry}
  - {agent: b, COUNT: )" + std::to_string(count) + R"(, BEHAVIOR: bot, CONTROLLER: beacon, INITIAL: {x: 'i', y: 1, theta: 0}, period: 0.05}
  COMMUNICATION:
)" + communication;
}

struct Trial {
  MessageStats stats;
  // An event's topic and reason point into the engine, gone after run(): they are copied.
  std::vector<MessageEvent> events;
  std::vector<std::string> topics, reasons;  // of each event
};

Trial run(const std::string& yaml, int steps) {
  const WorldConfig world = parse_world(yaml, "topics.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  engine.keep_message_events(true);
  Trial out;
  for (int k = 0; k < steps; ++k) {
    engine.step();
    for (const MessageEvent& e : engine.message_events()) {
      out.events.push_back(e);
      out.topics.emplace_back(e.topic);
      out.reasons.emplace_back(e.reason);
    }
  }
  out.stats = engine.message_stats();
  return out;
}

std::string load_error(const std::string& yaml) {
  try {
    const WorldConfig world = parse_world(yaml, "topics.yaml", {});
    PluginLoader p = plugins();
    Engine engine(world, p, 1);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(TopicChains, EachTopicGoesThroughItsOwnChain) {
  for (const std::string& communication : {std::string("    default: []\n    telemetry:\n    - {plugin: drop, probability: 1}\n"),
                                           std::string("    telemetry:\n    - {plugin: drop, probability: 1}\n")}) {
    const Trial r = run(teams(communication), 60);
    ASSERT_EQ(r.stats.stages.size(), 1u);
    EXPECT_EQ(r.stats.stages[0].plugin, "drop");
    EXPECT_EQ(r.stats.stages[0].topic, "telemetry");
    std::size_t telemetry_sent = 0, beacon_sent = 0, dropped = 0, delivered = 0;
    for (std::size_t k = 0; k < r.events.size(); ++k) {
      const MessageEvent& e = r.events[k];
      const bool telemetry = r.topics[k] == "telemetry";
      if (e.kind == MessageEvent::Kind::sent) (telemetry ? telemetry_sent : beacon_sent) += 1;
      if (e.kind == MessageEvent::Kind::dropped) {
        EXPECT_TRUE(telemetry) << "only telemetry passes the lossy chain";
        EXPECT_EQ(e.stage, 0);
        ++dropped;
      }
      if (e.kind == MessageEvent::Kind::delivered) {
        EXPECT_FALSE(telemetry) << "the default chain is ideal";
        ++delivered;
      }
    }
    EXPECT_EQ(telemetry_sent, 3u * 12);  // 3 agents, sends at steps 0, 5, ..., 55
    EXPECT_EQ(beacon_sent, 3u * 12);
    EXPECT_EQ(dropped, telemetry_sent * 5) << "every telemetry broadcast to each of the 5 others";
    EXPECT_EQ(delivered + r.stats.in_flight, beacon_sent * 5);
  }
}

TEST(TopicChains, ADefaultOnlyMapIsTheSingleChain) {
  const Trial list = run(teams("  - plugin: drop\n    probability: 0.3\n"), 100);
  const Trial map = run(teams("    default:\n    - plugin: drop\n      probability: 0.3\n"), 100);
  ASSERT_GT(list.stats.dropped, 0u);
  EXPECT_EQ(map.stats.dropped, list.stats.dropped) << "the same seeds, the same draws";
  EXPECT_EQ(map.stats.delivered, list.stats.delivered);
  ASSERT_EQ(map.events.size(), list.events.size());
  for (std::size_t k = 0; k < map.events.size(); ++k) {
    EXPECT_EQ(map.events[k].kind, list.events[k].kind) << k;
    EXPECT_EQ(map.events[k].receiver, list.events[k].receiver) << k;
  }
}

// Observers draw links from the default chain, or when it has no stages from the first topic
// chain that has some: here `beacon`'s range, with circles of 0.5 m around team b's agents,
// 1 m apart, so that none of them reaches another (telemetry's empty chain would let everyone).
TEST(TopicChains, ObserversSeeTheFirstTopicChainWithStagesWhenTheDefaultHasNone) {
  std::string yaml = teams("    telemetry: []\n    beacon:\n    - {plugin: range}\n    other:\n    - {plugin: drop, probability: 0}\n");
  const std::string team_b = "period: 0.05}";
  yaml.replace(yaml.rfind(team_b), team_b.size(), "period: 0.05, COMMUNICATION_AREA: circle(0.5)}");
  const WorldConfig world = parse_world(yaml, "topics.yaml", {});
  ASSERT_EQ(world.topic_communication.size(), 3u);
  EXPECT_EQ(world.linked_chain_index(), 2u) << "telemetry's chain is empty: beacon's, the second topic chain";
  EXPECT_EQ(&world.linked_chain(), &world.topic_communication[1].stages);
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  engine.step();  // every beacon sends at its first control step
  const std::span<const AgentId> senders = engine.router().senders();
  EXPECT_EQ(std::vector<AgentId>(senders.begin(), senders.end()), (std::vector<AgentId>{3, 4, 5})) << "team b, on topic beacon";
  const FilterTable* filter = engine.router().filter();
  ASSERT_NE(filter, nullptr) << "the range stage's table";
  for (AgentId s : senders) {
    EXPECT_FALSE(filter->hears_everyone(s));
    const std::span<const AgentId> r = filter->receivers(s);
    EXPECT_EQ(std::vector<AgentId>(r.begin(), r.end()), std::vector<AgentId>{s}) << "agent " << s << " reaches only itself";
  }
}

TEST(TopicChains, TheTraceNamesTheTopicsStagesAndTheirNames) {
  const WorldConfig world = parse_world(teams("    default: [{plugin: drop, probability: 0.5}]\n    telemetry: [{plugin: drop, name: lossy, probability: 0.5}]\n"),
                                        "topics.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  engine.keep_message_events(true);
  const std::filesystem::path file = std::filesystem::path(::testing::TempDir()) / "topic_chains_trace.csv";
  {
    TraceWriter trace(file, engine.database(), engine.message_stats(), world.time_step);
    for (int k = 0; k < 30; ++k) {
      engine.step();
      trace.write(engine.message_events());
    }
    trace.flush();
  }
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find(",telemetry,"), std::string::npos);
  EXPECT_NE(text.str().find(",telemetry/0:lossy,random loss"), std::string::npos) << "telemetry's own chain, its stage by its name";
  EXPECT_NE(text.str().find(",0:drop,random loss"), std::string::npos) << "the default chain, named as without topics";
  std::filesystem::remove(file);
}

TEST(TopicChains, ConfigErrorsNameTheirPlace) {
  const std::string not_a_list = load_error(teams("    telemetry: 3\n"));
  EXPECT_NE(not_a_list.find("topics.yaml:14:16: COMMUNICATION: telemetry: expected a list of channel stages"), std::string::npos)
      << not_a_list;
  const std::string twice = load_error(teams("    telemetry: []\n    telemetry: []\n"));
  EXPECT_NE(twice.find("duplicate key 'telemetry'"), std::string::npos) << twice;
  const std::string unknown = load_error(teams("    telemetry:\n    - {plugin: drop, probablity: 1}\n"));
  EXPECT_NE(unknown.find("channel 'drop' has no parameter 'probablity'"), std::string::npos) << unknown;
  const std::string missing = load_error(teams("    telemetry:\n    - plugin: dorp\n"));
  EXPECT_NE(missing.find("topics.yaml:15:15: COMMUNICATION: telemetry: "), std::string::npos) << missing;
}

// drop's probability goes 0 -> 1 at 0.5 s and back at 1.0 s: exactly the messages sent in
// between are lost, and the stage's random stream goes on where it was.
TEST(ParameterChanges, AScheduleSetsAnotherStagesParameterFromItsTime) {
  const Trial r = run(teams(R"(
  - plugin: drop
    probability: 0
  - plugin: schedule
    events:
    - {from: 0.5, set: {drop: {probability: 1}}}
    - {from: 1.0, set: {drop: {probability: 0}}}
)"),
                    150);
  std::uint64_t first_lost = ~0ull, last_lost = 0;
  std::size_t delivered_between = 0, delivered_after = 0;
  for (std::size_t k = 0; k < r.events.size(); ++k) {
    const MessageEvent& e = r.events[k];
    if (e.kind == MessageEvent::Kind::dropped) {
      EXPECT_EQ(r.reasons[k], "random loss");
      first_lost = std::min(first_lost, e.sent_step);
      last_lost = std::max(last_lost, e.sent_step);
    }
    if (e.kind == MessageEvent::Kind::delivered) (e.sent_step < 50 ? delivered_after : e.sent_step < 100 ? delivered_between : delivered_after) += 1;
  }
  EXPECT_EQ(first_lost, 50u) << "the first broadcast sent at 0.5 s";
  EXPECT_EQ(last_lost, 95u) << "the last one before 1.0 s";
  EXPECT_EQ(delivered_between, 0u);
  EXPECT_GT(delivered_after, 0u);
  EXPECT_EQ(r.stats.dropped, 10u * 6 * 5) << "10 rounds of 6 broadcasts to 5 others";
}

// Two stages of one plugin: the one given a `name` is set by it, the other keeps its own
// parameters; statistics and traces call the named one by its name.
TEST(ParameterChanges, ANamedStageIsSetByItsName) {
  const Trial r = run(teams(R"(
  - {plugin: drop, name: lossy, probability: 0}
  - {plugin: drop, probability: 0}
  - plugin: schedule
    events:
    - {from: 0.5, set: {lossy: {probability: 1}}}
)"),
                      100);
  ASSERT_EQ(r.stats.stages.size(), 3u);
  EXPECT_EQ(r.stats.stages[0].plugin, "drop");
  EXPECT_EQ(r.stats.stages[0].name, "lossy");
  EXPECT_EQ(r.stats.stages[0].label(), "lossy");
  EXPECT_EQ(r.stats.stages[1].name, "");
  EXPECT_EQ(r.stats.stages[1].label(), "drop");
  EXPECT_EQ(r.stats.stages[0].dropped, 10u * 6 * 5) << "10 rounds of 6 broadcasts to 5 others, from 0.5 s";
  EXPECT_EQ(r.stats.stages[1].dropped, 0u);
  for (const MessageEvent& e : r.events)
    if (e.kind == MessageEvent::Kind::dropped) {
      EXPECT_GE(e.sent_step, 50u);
    }
}

TEST(ParameterChanges, ADelayChangesForTheMessagesSentFromThen) {
  const Trial r = run(teams(R"(
  - plugin: delay
    mean: 0.02
  - plugin: schedule
    events:
    - {from: 0.3, set: {delay: {mean: 0.05}}}
)"),
                      100);
  std::size_t before = 0, after = 0;
  for (const MessageEvent& e : r.events) {
    if (e.kind != MessageEvent::Kind::delivered) continue;
    EXPECT_EQ(e.step - e.sent_step, e.sent_step < 30 ? 2u : 5u) << "sent at step " << e.sent_step;
    (e.sent_step < 30 ? before : after) += 1;
  }
  EXPECT_GT(before, 0u);
  EXPECT_GT(after, 0u);
}

TEST(ParameterChanges, ErrorsNameTheirPlaceAtLoad) {
  const auto error = [](const std::string& stages) { return load_error(teams(stages)); };
  const std::string drop = "  - {plugin: drop, probability: 0.1}\n";
  const std::string schedule = "  - plugin: schedule\n    events:\n";
  const std::string no_stage = error(drop + schedule + "    - {from: 1, set: {dorp: {probability: 1}}}\n");
  EXPECT_NE(no_stage.find("topics.yaml:17:29: "), std::string::npos) << no_stage;
  EXPECT_NE(no_stage.find("no stage 'dorp' in COMMUNICATION (stages: drop, schedule)"), std::string::npos) << no_stage;
  const std::string no_parameter = error(drop + schedule + "    - {from: 1, set: {drop: {p: 1}}}\n");
  EXPECT_NE(no_parameter.find("channel 'drop' has no parameter 'p' (parameters: probability)"), std::string::npos) << no_parameter;
  const std::string bad_value = error(drop + schedule + "    - {from: 1, set: {drop: {probability: 2}}}\n");
  EXPECT_NE(bad_value.find("topics.yaml:17:43: probability must be between 0 and 1, got 2"), std::string::npos) << bad_value;
  const std::string fixed = error("  - plugin: range\n" + schedule + "    - {from: 1, set: {range: {area: both}}}\n");
  EXPECT_NE(fixed.find("channel 'range': its parameters cannot change during a run"), std::string::npos) << fixed;
  const std::string two = error(drop + drop + schedule + "    - {from: 1, set: {drop: {probability: 1}}}\n");
  EXPECT_NE(two.find("'drop' is more than one stage of COMMUNICATION: which one is meant is unclear (give each a `name`"),
            std::string::npos)
      << two;
  const std::string named = "  - {plugin: drop, name: lossy, probability: 0.1}\n";
  const std::string by_plugin = error(named + schedule + "    - {from: 1, set: {drop: {probability: 1}}}\n");
  EXPECT_NE(by_plugin.find("no stage 'drop' in COMMUNICATION (stages: lossy, schedule)"), std::string::npos) << by_plugin;
  const std::string twice = error(named + named);
  EXPECT_NE(twice.find("topics.yaml:15:26: name: 'lossy' is already the name of another stage of COMMUNICATION (at 14:14)"),
            std::string::npos)
      << twice;
  const std::string invalid = error("  - {plugin: drop, name: 2nd, probability: 0.1}\n");
  EXPECT_NE(invalid.find("topics.yaml:14:26: name: '2nd' is not a valid name"), std::string::npos) << invalid;
  const std::string until = error(drop + schedule + "    - {from: 1, until: 2, set: {drop: {probability: 1}}}\n");
  EXPECT_NE(until.find("until: a set holds until a later event sets the parameters again"), std::string::npos) << until;
  const std::string empty = error(drop + schedule + "    - {from: 1, set: {drop: 1}}\n");
  EXPECT_NE(empty.find("set: drop: expected that stage's parameters"), std::string::npos) << empty;
}

TEST(ChannelFailures, AFailingStageNamesItselfItsChainAndTheStep) {
  const WorldConfig world =
      parse_world(teams("    telemetry:\n    - plugin: ideal\n    - {plugin: throwing_channel, at_step: 30}\n"), "topics.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  std::string error;
  int k = 0;
  try {
    for (; k < 100; ++k) engine.step();
  } catch (const ChannelError& e) {
    error = e.what();
  }
  EXPECT_EQ(k, 30) << "the first step whose messages reach it";
  EXPECT_EQ(error, "channel 'throwing_channel' (stage 2 of COMMUNICATION: telemetry) failed at step 30: the channel model broke");
}

// On several threads, the same error, after the same messages were counted, and the same
// drops: with 400 senders at step 30 the threads evaluate team b's (on the default chain, after
// team a's in sending order) while the first of team a's fails; those do not count.
TEST(ChannelFailures, AFailingStageOnThreadsIsReportedAsOnOne) {
  const WorldConfig world = parse_world(teams("    default:\n    - {plugin: drop, probability: 0.5}\n"
                                              "    telemetry:\n    - {plugin: throwing_channel, at_step: 30, concurrent: 1}\n",
                                              200),
                                        "topics.yaml", {});
  const auto failure = [&](unsigned threads) {
    PluginLoader p = plugins();
    Engine engine(world, p, threads);
    int k = 0;
    try {
      for (; k < 100; ++k) engine.step();
    } catch (const ChannelError& e) {
      const MessageStats& s = engine.message_stats();
      return std::to_string(k) + ": " + e.what() + " (" + std::to_string(s.sent) + " sent, " + std::to_string(s.delivered) +
             " delivered, " + std::to_string(s.dropped) + " dropped)";
    }
    return std::string("no error");
  };
  const std::string one = failure(1);
  EXPECT_EQ(one.rfind("30: channel 'throwing_channel' (stage 1 of COMMUNICATION: telemetry) failed at step 30: the channel model broke", 0), 0u)
      << one;
  EXPECT_EQ(failure(3), one);
}

// Channels in a whole run: beacon agents in the engine, in-process, with COMMUNICATION
// chains; the router's statistics checked against counts computed by brute force.
#include "csv.hpp"
#include "engine.hpp"
#include "trace_summary.hpp"
#include "trace_writer.hpp"

#include <fmt/format.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using namespace ascari;

namespace {

PluginLoader plugins() { return PluginLoader({ASCARI_PLUGIN_DIR}); }

// Static beacons (v = w = 0) at random places in a 20 m square with radii 2 .. 6 m, their
// counters visible as commands.
std::string beacon_world(const std::string& communication, const std::string& beacon_parameters = "", int count = 40,
                         const std::string& seed = "7") {
  return R"(
WORLD:
  TIME_STEP: 0.01
  SEED: )" + seed + R"(
  BEHAVIORS:
  - name: beacon_bot
    states: [x, y, theta]
    control_commands: [v, w, beacon_sent, beacon_heard, beacon_heard_from, beacon_gaps]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: b
    COUNT: )" + std::to_string(count) + R"(
    BEHAVIOR: beacon_bot
    CONTROLLER: beacon
    COMMUNICATION_AREA: circle(4 + 2*sin(i))
    INITIAL: {x: 'rand(0, 20)', y: 'rand(0, 20)', theta: 0}
)" + beacon_parameters + R"(
  COMMUNICATION:
)" + communication;
}

// Unicycle bots (behaviour `bot`): the AGENTS entries and the COMMUNICATION chain given.
std::string bot_world(const std::string& seed, const std::string& agents, const std::string& communication) {
  return R"(
WORLD:
  TIME_STEP: 0.01
  SEED: )" + seed + R"(
  BEHAVIORS:
  - name: bot
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
)" + agents + "  COMMUNICATION:\n" + communication;
}

bool some_line_has(const std::vector<std::string>& lines, const std::string& text) {
  return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(text) != std::string::npos; });
}

// For each sender, how many others are within its radius (range's default area: sender).
std::vector<std::uint64_t> neighbours(const Engine& engine) {
  const StateDatabase& db = engine.database();
  const std::size_t n = db.size();
  std::vector<std::uint64_t> out(n, 0);
  for (std::size_t s = 0; s < n; ++s) {
    const double R = engine.world().agents[s].area.radius;
    for (std::size_t r = 0; r < n; ++r) {
      if (r == s) continue;
      const double dx = db.state(r)[0] - db.state(s)[0], dy = db.state(r)[1] - db.state(s)[1];
      out[s] += dx * dx + dy * dy <= R * R;
    }
  }
  return out;
}

double command(const Engine& engine, std::size_t agent, std::size_t k) { return engine.database().command(agent)[k]; }
enum { beacon_sent = 2, beacon_heard = 3, beacon_heard_from = 4, beacon_gaps = 5 };

struct Outcome {
  MessageStats stats;
  std::vector<std::uint64_t> neighbours;
  std::vector<double> heard, heard_from;
  double gaps = 0;  // messages whose counter was not the one expected from their sender
};

// in_order: no channel in the chain reorders messages (no jitter).
Outcome run(const std::string& yaml, int steps, unsigned threads = 1, bool in_order = true) {
  const WorldConfig world = parse_world(yaml, "channels.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, threads);
  for (int k = 0; k < steps; ++k) engine.step();
  Outcome out{engine.message_stats(), neighbours(engine), {}, {}};
  for (std::size_t i = 0; i < engine.database().size(); ++i) {
    if (engine.database().command(i).size() <= beacon_gaps) continue;  // a behaviour without the counters
    out.heard.push_back(command(engine, i, beacon_heard));
    out.heard_from.push_back(command(engine, i, beacon_heard_from));
    EXPECT_EQ(command(engine, i, beacon_sent), static_cast<double>(engine.message_stats().agents[i].sent));
    out.gaps += command(engine, i, beacon_gaps);
    // A gap is a loss or a reordering.
    if (engine.message_stats().dropped == 0 && in_order) {
      EXPECT_EQ(command(engine, i, beacon_gaps), 0.0);
    }
  }
  return out;
}

TEST(ChannelRuns, RangeThenDropAccountsForEveryPair) {
  const std::string yaml = beacon_world(R"(
  - plugin: range
  - plugin: drop
    probability: 0.2
)");
  // 200 steps of 0.01 s, a broadcast every 0.1 s from t = 0: 20 per agent.
  const Outcome r = run(yaml, 200);
  const MessageStats& s = r.stats;
  const std::uint64_t per_agent = 20;
  EXPECT_EQ(s.sent, 40 * per_agent);
  std::uint64_t attempted = 0;
  for (std::size_t a = 0; a < 40; ++a) {
    EXPECT_EQ(s.agents[a].sent, per_agent);
    EXPECT_EQ(s.agents[a].delivered + s.agents[a].dropped, per_agent * r.neighbours[a]) << "agent " << a;
    attempted += per_agent * r.neighbours[a];
  }
  ASSERT_GT(attempted, 1000u);  // the world is not trivially empty
  EXPECT_EQ(s.delivered + s.dropped + s.in_flight, attempted);
  EXPECT_EQ(s.in_flight, 0u);  // the last broadcasts (step 190) were due at step 191

  // Broadcasts out of range are not drops; every drop is the drop stage's, for its reason.
  ASSERT_EQ(s.stages.size(), 2u);
  EXPECT_EQ(s.stages[0].plugin, "range");
  EXPECT_EQ(s.stages[0].dropped, 0u);
  EXPECT_EQ(s.stages[1].plugin, "drop");
  EXPECT_EQ(s.stages[1].dropped, s.dropped);
  EXPECT_EQ(s.stages[1].reasons.size(), 1u);
  EXPECT_EQ(s.stages[1].reasons.at("random loss"), s.dropped);
  const double sigma = std::sqrt(static_cast<double>(attempted) * 0.2 * 0.8);
  EXPECT_NEAR(static_cast<double>(s.dropped), 0.2 * static_cast<double>(attempted), 4 * sigma);

  // What the beacons heard is what was delivered, all one step after sending.
  double heard = 0;
  for (double h : r.heard) heard += h;
  EXPECT_EQ(heard, static_cast<double>(s.delivered));
  EXPECT_EQ(s.delay_steps.size(), 1u);
  EXPECT_EQ(s.delay_steps.at(1), s.delivered);

  // The same with two threads, and another realisation with another seed.
  const Outcome two = run(yaml, 200, 2);
  EXPECT_EQ(two.stats.delivered, s.delivered);
  EXPECT_EQ(two.stats.dropped, s.dropped);
  for (std::size_t a = 0; a < 40; ++a) EXPECT_EQ(two.stats.agents[a].received, s.agents[a].received);
  EXPECT_EQ(two.heard, r.heard);
}

TEST(ChannelRuns, ASeedChangesTheDropsButNotTheAccounting) {
  const std::string chain = R"(
  - plugin: range
  - plugin: drop
    probability: 0.2
)";
  const Outcome a = run(beacon_world(chain, "", 40, "7"), 200);
  // SEED also moves the agents (rand in INITIAL), so compare each against its own brute force.
  const Outcome b = run(beacon_world(chain, "", 40, "8"), 200);
  for (const Outcome* r : {&a, &b}) {
    std::uint64_t attempted = 0;
    for (std::uint64_t n : r->neighbours) attempted += 20 * n;
    EXPECT_EQ(r->stats.delivered + r->stats.dropped + r->stats.in_flight, attempted);
  }
  EXPECT_NE(a.heard, b.heard);
}

// A sender's losses on a link are its own: agents added to the world after it, sending every
// step, change nothing of which of its messages each random stage drops, delays or weakens on
// the way to whom. The stages draw per message of the sender, not per message of the run.
TEST(ChannelRuns, ALinksLossesDoNotChangeWhenOtherAgentsSendMore) {
  const auto first_agents_events = [](bool chatter) {
    std::string agents = "  - {agent: a, COUNT: 4, BEHAVIOR: bot, CONTROLLER: beacon, INITIAL: {x: '3*i', y: 0, theta: 0}, period: 0.02}\n";
    if (chatter) agents += "  - {agent: c, COUNT: 6, BEHAVIOR: bot, CONTROLLER: beacon, INITIAL: {x: 'i', y: 2, theta: 0}, period: 0.01}\n";
    const std::string yaml = bot_world("5", agents, R"(  - plugin: radio
    exponent: 3.5
    shadowing: 6
    noise_floor: -80
  - plugin: burst_loss
    p_good_bad: 0.2
    p_bad_good: 0.3
  - plugin: drop
    probability: 0.3
  - plugin: delay
    mean: 0.02
    jitter: 0.02
)");
    const WorldConfig world = parse_world(yaml, "chatter.yaml", {});
    PluginLoader p = plugins();
    Engine engine(world, p, 2);
    engine.keep_message_events(true);
    std::vector<std::string> lines;
    for (int k = 0; k < 150; ++k) {
      engine.step();
      for (const MessageEvent& e : engine.message_events())
        if (e.kind != MessageEvent::Kind::sent && e.sender < 4 && e.receiver < 4)
          lines.push_back(fmt::format("{} {}>{} sent {} at {} stage {} '{}' rssi {}", static_cast<int>(e.kind), e.sender, e.receiver,
                                      e.sent_step, e.step, e.stage, e.reason, e.reception.rssi));
    }
    std::sort(lines.begin(), lines.end());  // deliveries come in their step's order of receivers
    return lines;
  };
  const std::vector<std::string> quiet = first_agents_events(false), busy = first_agents_events(true);
  ASSERT_GT(quiet.size(), 500u);
  for (const char* reason : {"'packet error'", "'random loss'", "'burst loss (bad state)'"})
    EXPECT_TRUE(some_line_has(quiet, reason)) << reason;
  ASSERT_EQ(busy.size(), quiet.size());
  for (std::size_t k = 0; k < quiet.size(); ++k) ASSERT_EQ(busy[k], quiet[k]) << "event " << k;
}

TEST(ChannelRuns, DelayIsQuantisedToSteps) {
  // 0.05 s at TIME_STEP 0.01: every message readable five steps after it was sent.
  const Outcome r = run(beacon_world(R"(
  - plugin: range
  - plugin: delay
    mean: 0.05
)"),
                    200);
  ASSERT_GT(r.stats.delivered, 0u);
  EXPECT_EQ(r.stats.delay_steps.size(), 1u);
  EXPECT_EQ(r.stats.delay_steps.at(5), r.stats.delivered);
  EXPECT_EQ(r.stats.dropped, 0u);
  EXPECT_EQ(r.stats.in_flight, 0u);

  // With jitter 0.02: between round(0.03 / 0.01) = 3 and round(0.07 / 0.01) = 7 steps; with a
  // broadcast at every step, later messages overtake earlier ones.
  const Outcome j = run(beacon_world(R"(
  - plugin: range
  - plugin: delay
    mean: 0.05
    jitter: 0.02
)",
                                     "    period: 0.01\n"),
                         200, 1, false);
  EXPECT_GT(j.gaps, 0.0);  // jitter reorders
  std::uint64_t total = 0;
  for (const auto& [steps, count] : j.stats.delay_steps) {
    EXPECT_GE(steps, 3u);
    EXPECT_LE(steps, 7u);
    total += count;
  }
  EXPECT_EQ(total, j.stats.delivered);
  EXPECT_GE(j.stats.delay_steps.size(), 4u);
}

TEST(ChannelRuns, BandwidthLimitsTheDeliveredBytes) {
  // Two beacons 1 m apart, broadcasting at every step 200 bytes of padding (240 bytes on the
  // wire: three doubles, the counter, the padding's length and the padding), 24 kB/s offered
  // each, through 4 kB/s transmitters: each delivers 4 kB/s.
  const std::string yaml = R"(
WORLD:
  TIME_STEP: 0.01
  BEHAVIORS:
  - name: still
    states: [x, y, theta]
    DYNAMIC_MAP: {x: '0', y: '0', theta: '0'}
  AGENTS:
  - agent: b
    COUNT: 2
    BEHAVIOR: still
    CONTROLLER: beacon
    INITIAL: {x: i, y: 0, theta: 0}
    period: 0.01
    payload: 200
  COMMUNICATION:
  - plugin: bandwidth
    sender_rate: 4000
)";
  const Outcome r = run(yaml, 1000);  // 10 s
  EXPECT_EQ(r.stats.sent, 2000u);
  EXPECT_EQ(r.stats.bytes_sent, 2000u * 240u);
  const double rate = static_cast<double>(r.stats.bytes_delivered) / 2 / 10.0;
  EXPECT_NEAR(rate, 4000.0, 0.05 * 4000.0);
  EXPECT_EQ(r.stats.delivered + r.stats.in_flight, 2000u);  // unbounded queue: nothing dropped

  // With a 2400-byte queue the excess is dropped and counted; the rate stays.
  std::string bounded = yaml + "    queue: 2400\n";
  const Outcome q = run(bounded, 1000);
  EXPECT_GT(q.stats.dropped, 1500u);
  EXPECT_EQ(q.stats.stages[0].reasons.at("bandwidth queue full"), q.stats.dropped);
  EXPECT_EQ(q.stats.delivered + q.stats.dropped + q.stats.in_flight, 2000u);
  EXPECT_NEAR(static_cast<double>(q.stats.bytes_delivered) / 2 / 10.0, 4000.0, 0.05 * 4000.0);
}

TEST(ChannelRuns, IdealIsLikeNoChain) {
  const Outcome r = run(beacon_world("  - plugin: ideal\n", "", 10), 100);
  EXPECT_EQ(r.stats.sent, 100u);
  EXPECT_EQ(r.stats.delivered, 100u * 9u);
  for (double from : r.heard_from) EXPECT_EQ(from, 9.0);
}

// What each beacon counts (messages heard, distinct senders, gaps in a sender's counters),
// against the same counts made from the delivery events, with beacons driving circles among
// more neighbours than the six whose counters a beacon keeps in its object: senders leave
// those six and come back, new ones are met, and losses make gaps.
TEST(ChannelRuns, BeaconsCountWhatTheEventsSayTheyHeard) {
  const WorldConfig world =
      parse_world(beacon_world("  - plugin: range\n  - plugin: drop\n    probability: 0.2\n", "    v: 1\n    w: '0.3 + 0.2*sin(i)'\n", 60),
                  "counts.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 2);
  engine.keep_message_events(true);
  const std::size_t n = engine.database().size();
  std::map<std::uint64_t, std::uint64_t> counter_of;  // message -> its sender's counter
  std::vector<std::uint64_t> sent(n, 0), heard(n, 0), gaps(n, 0);
  std::vector<std::map<AgentId, std::uint64_t>> expected(n);  // receiver -> sender -> counter expected next
  for (int k = 0; k < 1500; ++k) {
    engine.step();
    for (const MessageEvent& e : engine.message_events()) {
      if (e.kind == MessageEvent::Kind::sent) counter_of[e.message] = sent[e.sender]++;
      if (e.kind != MessageEvent::Kind::delivered) continue;
      const std::uint64_t counter = counter_of.at(e.message);
      std::uint64_t& next = expected[e.receiver][e.sender];  // 0 for a sender not heard before
      gaps[e.receiver] += counter != next;
      next = counter + 1;
      ++heard[e.receiver];
    }
  }
  std::size_t more_than_six = 0;
  std::uint64_t all_gaps = 0;
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(command(engine, i, beacon_heard), static_cast<double>(heard[i])) << "agent " << i;
    EXPECT_EQ(command(engine, i, beacon_heard_from), static_cast<double>(expected[i].size())) << "agent " << i;
    EXPECT_EQ(command(engine, i, beacon_gaps), static_cast<double>(gaps[i])) << "agent " << i;
    more_than_six += expected[i].size() > 6;
    all_gaps += gaps[i];
  }
  EXPECT_GT(more_than_six, n / 2);
  EXPECT_GT(all_gaps, 100u);
}

TEST(ChannelRuns, ParameterErrorsInTheConfigNameTheirPlace) {
  const std::string yaml = beacon_world(R"(
  - plugin: range
  - plugin: drop
    probability: 2
)");
  // Where "2" is: its line and column (1-based).
  const std::size_t at = yaml.find("probability: 2") + std::string("probability: ").size();
  const std::size_t line = static_cast<std::size_t>(std::count(yaml.begin(), yaml.begin() + static_cast<long>(at), '\n')) + 1;
  const std::size_t column = at - yaml.rfind('\n', at);
  const std::string where = "channels.yaml:" + std::to_string(line) + ":" + std::to_string(column);
  try {
    const WorldConfig world = parse_world(yaml, "channels.yaml", {});
    PluginLoader p = plugins();
    Engine engine(world, p, 1);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), where + ": probability must be between 0 and 1, got 2");
  }
  try {
    const WorldConfig world = parse_world(beacon_world("  - plugin: range\n    area: sometimes\n"), "channels.yaml", {});
    PluginLoader p = plugins();
    Engine engine(world, p, 1);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(": area must be sender, receiver, both or either, got 'sometimes'"), std::string::npos)
        << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("channels.yaml:", 0), 0u) << e.what();
  }
}

}  // namespace

// The per-message events agree with the statistics, message by message: each sent message
// is one `sent` event, each pair offered to a receiver ends delivered or dropped exactly once,
// a delivery comes at least one step after its sending, and a drop names its stage and reason.
// Stages that allow it (range, line_of_sight, radio, drop, delay) make their rows and see a
// step's senders on several threads at once: every event, in the same order, what each beacon
// heard at each step, and every count, per agent and per delay, are those of one thread, with
// walls or without.
TEST(ChannelRuns, EveryEventIsTheSameOnOneAndThreeThreads) {
  const std::string lossy_tail = R"(
  - plugin: radio
    shadowing: 6
    exponent: 3.5
    noise_floor: -80
    sensitivity: -75
  - plugin: drop
    probability: 0.2
  - plugin: burst_loss
    p_good_bad: 0.05
    p_bad_good: 0.5
  - plugin: delay
    mean: 0.03
    jitter: 0.02
  - plugin: schedule
    events:
    - {from: 0.2, until: 0.4, loss: 0.5}
)";
  const std::string walls = R"(  OBSTACLES:
  - {wall: [[5, 0], [5, 14]]}
  - {wall: [[10, 6], [10, 20]]}
  - {polygon: [[13, 3], [16, 3], [16, 6], [13, 6]]}
)";
  std::uint64_t without_walls = 0;  // deliveries
  for (const bool with_walls : {false, true}) {
    SCOPED_TRACE(with_walls ? "[range, line_of_sight, radio, drop, burst_loss, delay, schedule], walls" : "[range, radio, drop, burst_loss, delay, schedule]");
    std::string text = beacon_world(std::string("  - plugin: range") + (with_walls ? "\n  - plugin: line_of_sight" : "") + lossy_tail, "", 200);
    if (with_walls) text.insert(text.find("  BEHAVIORS:"), walls);
    const WorldConfig world = parse_world(text, "threads.yaml", {});
    const auto events_of = [&](unsigned threads) {
      PluginLoader p = plugins();
      Engine engine(world, p, threads);
      engine.keep_message_events(true);
      std::vector<std::string> lines;
      for (int k = 0; k < 60; ++k) {
        engine.step();
        for (const MessageEvent& e : engine.message_events())
          lines.push_back(fmt::format("{} {} {}>{} {}B sent {} at {} stage {} '{}' dx {} dy {} rssi {}", static_cast<int>(e.kind),
                                      e.message, e.sender, e.receiver, e.bytes, e.sent_step, e.step, e.stage, e.reason, e.reception.dx,
                                      e.reception.dy, e.reception.rssi));
        for (std::size_t a = 0; a < world.agents.size(); ++a)
          lines.push_back(fmt::format("step {} agent {} heard {} from {} gaps {}", k, a, command(engine, a, beacon_heard),
                                      command(engine, a, beacon_heard_from), command(engine, a, beacon_gaps)));
      }
      const MessageStats& s = engine.message_stats();
      lines.push_back(fmt::format("sent {} delivered {} dropped {} in flight {} bytes {} {}", s.sent, s.delivered, s.dropped, s.in_flight,
                                  s.bytes_sent, s.bytes_delivered));
      for (const AgentMessageStats& a : s.agents)
        lines.push_back(fmt::format("agent sent {} delivered {} dropped {} received {} bytes {} {}", a.sent, a.delivered, a.dropped,
                                    a.received, a.bytes_sent, a.bytes_received));
      for (const auto& [steps, count] : s.delay_steps) lines.push_back(fmt::format("delay {}: {}", steps, count));
      for (const StageStats& st : s.stages)
        for (const auto& [reason, count] : st.reasons) lines.push_back(fmt::format("{}: {} {}", st.plugin, reason, count));
      return std::pair{lines, s.delivered};
    };
    const auto [one, delivered] = events_of(1);
    const auto [three, delivered_on_three] = events_of(3);
    ASSERT_GT(one.size(), 10000u);  // 200 senders a step, each heard by tens
    for (const char* reason : {"'packet error'", "'random loss'", "'scheduled loss'", "'burst loss (bad state)'"})
      EXPECT_TRUE(some_line_has(one, reason)) << reason;
    ASSERT_EQ(three.size(), one.size());
    for (std::size_t k = 0; k < one.size(); ++k) ASSERT_EQ(three[k], one[k]) << "event " << k;
    if (!with_walls) {
      without_walls = delivered;
    } else {
      EXPECT_LT(delivered, without_walls * 9 / 10) << "the walls block many links";
    }
  }
}

// Agents that move: at every step each broadcast reaches exactly the agents within its
// sender's radius at the states range saw (those after the sending step's integration), on
// three threads as on one. A row left over from an earlier step would keep reaching agents
// that moved away, or lose ones that came near.
TEST(ChannelRuns, RangeOnThreadsFollowsAgentsThatMove) {
  const WorldConfig world = parse_world(beacon_world("  - plugin: range\n", "    period: 0.01\n    v: '3 + 2*sin(i)'\n    w: 'cos(3*i)'\n", 120), "moving.yaml", {});
  for (unsigned threads : {1u, 3u}) {
    SCOPED_TRACE(std::to_string(threads) + " threads");
    PluginLoader p = plugins();
    Engine engine(world, p, threads);
    engine.keep_message_events(true);
    std::map<std::uint64_t, std::uint64_t> expected, delivered;  // per message
    for (int k = 0; k < 40; ++k) {
      engine.step();
      const std::vector<std::uint64_t> near = neighbours(engine);
      for (const MessageEvent& e : engine.message_events()) {
        if (e.kind == MessageEvent::Kind::sent) expected[e.message] = near[e.sender];
        if (e.kind == MessageEvent::Kind::delivered) ++delivered[e.message];
      }
    }
    ASSERT_EQ(expected.size(), 40u * 120u);
    std::size_t compared = 0, heard = 0;
    for (const auto& [message, count] : expected) {
      if (message >= 39u * 120u) break;  // the last step's are delivered after the run
      EXPECT_EQ(delivered[message], count) << "message " << message;
      ++compared;
      heard += count;
    }
    EXPECT_EQ(compared, 39u * 120u);
    EXPECT_GT(heard, compared) << "agents hear each other";
  }
}

TEST(ChannelRuns, MessageEventsAccountForEveryMessageAndPair) {
  const WorldConfig world =
      parse_world(beacon_world("  - plugin: range\n  - plugin: drop\n    probability: 0.3\n  - plugin: delay\n    mean: 0.03\n    jitter: 0.02\n"),
                  "events.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 2);
  engine.keep_message_events(true);
  std::map<std::uint64_t, std::uint64_t> sent_step;  // message -> step it was sent
  std::map<std::pair<std::uint64_t, AgentId>, int> outcomes;
  std::uint64_t sent = 0, delivered = 0, dropped = 0;
  for (int k = 0; k < 200; ++k) {
    engine.step();
    for (const MessageEvent& e : engine.message_events()) {
      EXPECT_EQ(e.topic, "beacon");
      switch (e.kind) {
        case MessageEvent::Kind::sent:
          ++sent;
          EXPECT_EQ(e.sent_step, static_cast<std::uint64_t>(k));
          EXPECT_TRUE(sent_step.emplace(e.message, e.sent_step).second) << "message " << e.message << " sent twice";
          break;
        case MessageEvent::Kind::delivered:
          ++delivered;
          ASSERT_TRUE(sent_step.count(e.message)) << "delivered before it was sent";
          EXPECT_GE(static_cast<std::uint64_t>(k), sent_step[e.message] + 1);
          EXPECT_EQ(++outcomes[std::make_pair(e.message, e.receiver)], 1);
          break;
        case MessageEvent::Kind::dropped:
          ++dropped;
          EXPECT_EQ(e.stage, 1) << "only the drop stage drops here";
          EXPECT_EQ(e.reason, "random loss");
          EXPECT_EQ(++outcomes[std::make_pair(e.message, e.receiver)], 1);
          break;
      }
      if (e.kind != MessageEvent::Kind::sent) {
        EXPECT_NE(e.receiver, e.sender) << "an agent never hears itself";
      }
    }
  }
  const MessageStats& s = engine.message_stats();
  EXPECT_EQ(sent, s.sent);
  EXPECT_EQ(delivered, s.delivered);
  EXPECT_EQ(dropped, s.dropped);
  EXPECT_GT(dropped, 0u);
  EXPECT_GT(delivered, 0u);
  EXPECT_EQ(outcomes.size(), s.delivered + s.dropped);
}

// schedule: a partition between two teams holds over its window only, and a scheduled loss
// of 1 stops every delivery from its start.
TEST(ChannelRuns, ScheduledCutsAndLossesHoldOverTheirWindows) {
  const std::string yaml = bot_world("3", R"(  - {agent: a, COUNT: 3, BEHAVIOR: bot, CONTROLLER: beacon, INITIAL: {x: 'i', y: 0, theta: 0}, period: 0.05}
  - {agent: b, COUNT: 3, BEHAVIOR: bot, CONTROLLER: beacon, INITIAL: {x: 'i', y: 1, theta: 0}, period: 0.05}
  - {agent: c, BEHAVIOR: bot, CONTROLLER: beacon, INITIAL: {x: 0, y: 2, theta: 0}, period: 0.05}
)",
                                     R"(  - plugin: schedule
    events:
    - {from: 0.5, until: 1.0, cut: [['a_*'], ['b_*']]}
    - {from: 1.5, loss: 1}
)");
  const WorldConfig world = parse_world(yaml, "schedule.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  engine.keep_message_events(true);
  const auto team = [&](AgentId id) { return engine.database().agent(id).name[0]; };
  std::size_t across_before = 0, across_during = 0, across_after = 0, to_c_during = 0, late = 0;
  for (int k = 0; k < 200; ++k) {
    engine.step();
    for (const MessageEvent& e : engine.message_events()) {
      if (e.kind != MessageEvent::Kind::delivered) continue;
      const double sent = static_cast<double>(e.sent_step) * 0.01;
      const bool across = team(e.sender) != 'c' && team(e.receiver) != 'c' && team(e.sender) != team(e.receiver);
      if (across) (sent < 0.5 ? across_before : sent < 1.0 ? across_during : across_after) += 1;
      if (team(e.receiver) == 'c' && sent >= 0.5 && sent < 1.0) ++to_c_during;
      if (sent >= 1.5) ++late;
    }
  }
  EXPECT_GT(across_before, 0u);
  EXPECT_EQ(across_during, 0u) << "the partition holds from 0.5 s to 1.0 s";
  EXPECT_GT(across_after, 0u) << "and is lifted after";
  EXPECT_GT(to_c_during, 0u) << "agents in no group are not cut off";
  EXPECT_EQ(late, 0u) << "a loss of 1 from 1.5 s on";
  const MessageStats& s = engine.message_stats();
  ASSERT_EQ(s.stages.size(), 1u);
  EXPECT_GT(s.stages[0].reasons.at("scheduled loss"), 0u);
  EXPECT_EQ(s.stages[0].reasons.count("filtered"), 0u) << "a cut broadcast is not a drop";
}

TEST(ChannelRuns, ScheduleEventErrorsNameTheirPlace) {
  const auto error = [](const std::string& events) {
    try {
      PluginLoader p = plugins();
      const WorldConfig world = parse_world(beacon_world("  - plugin: schedule\n    events:\n" + events), "s.yaml", {});
      Engine engine(world, p, 1);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error("    - {from: 1, loss: 2}\n").find("loss: expected a probability between 0 and 1"), std::string::npos);
  EXPECT_NE(error("    - {from: 1, cut: [[a]]}\n").find("cut: expected a list of at least two groups"), std::string::npos);
  EXPECT_NE(error("    - {from: 2, until: 1, loss: 0.1}\n").find("until must come after from"), std::string::npos);
  EXPECT_NE(error("    - {from: 1, loss: 0.1, cut: [[a], [b]]}\n").find("exactly one of cut, loss and set"), std::string::npos);
  const std::string unknown = error("    - {when: 1, loss: 0.1}\n");
  EXPECT_NE(unknown.find("s.yaml:"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("unknown key 'when' (known: from, until, cut, loss, set)"), std::string::npos) << unknown;
}

// A trace accounts for every message: one line per send, one per pair delivered or dropped,
// the counts equal to the statistics; ascari-trace's summary says the same.
// Walls that weaken: a at the origin, b 12 m away behind two walls, c 12 m away in sight of a
// and behind one wall from b. line_of_sight with wall_loss 10 then radio (no shadowing): a's
// messages reach b 20 dB weaker than c, and are lost as often as the radio's formula says for
// that power. Without wall_loss the walls block, as before.
TEST(ChannelRuns, WallsAttenuateBeforeTheRadioAndItsRssiTravelsWithTheMessage) {
  const auto world_with = [](const std::string& line_of_sight) {
    return R"(
WORLD:
  TIME_STEP: 0.01
  SEED: 5
  OBSTACLES:
  - {wall: [[4, -5], [4, 5]]}
  - {wall: [[8, -5], [8, 5]]}
  BEHAVIORS:
  - name: beacon_bot
    states: [x, y, theta]
    control_commands: [v, w, beacon_sent, beacon_heard, beacon_heard_from, beacon_gaps]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - {agent: a, BEHAVIOR: beacon_bot, CONTROLLER: beacon, period: 0.01, INITIAL: {x: 0, y: 0, theta: 0}}
  - {agent: b, BEHAVIOR: beacon_bot, CONTROLLER: beacon, period: 0.01, INITIAL: {x: 12, y: 0, theta: 0}}
  - {agent: c, BEHAVIOR: beacon_bot, CONTROLLER: beacon, period: 0.01, INITIAL: {x: 0, y: 12, theta: 0}}
  COMMUNICATION:
)" + line_of_sight + R"(
  - plugin: radio
    shadowing: 0
    sensitivity: -1000
)";
  };
  struct Link {
    std::uint64_t delivered = 0, dropped = 0;
    std::set<double> rssi;
    std::size_t bytes = 0;
  };
  const auto run_links = [&](const std::string& line_of_sight) {
    const WorldConfig world = parse_world(world_with(line_of_sight), "walls.yaml", {});
    PluginLoader p = plugins();
    Engine engine(world, p, 1);
    engine.keep_message_events(true);
    std::map<std::pair<AgentId, AgentId>, Link> links;
    for (int k = 0; k < 1001; ++k) {
      engine.step();
      for (const MessageEvent& e : engine.message_events()) {
        if (e.kind == MessageEvent::Kind::sent || e.sent_step >= 1000) continue;  // the last step's are not all done
        Link& l = links[{e.sender, e.receiver}];
        l.bytes = e.bytes;
        if (e.kind == MessageEvent::Kind::delivered) {
          ++l.delivered;
          l.rssi.insert(e.reception.rssi);
        } else {
          ++l.dropped;
          EXPECT_EQ(e.reason, "packet error");
        }
      }
    }
    return links;
  };
  // The radio's received power with its defaults, less the walls', and its packet error rate
  // (BPSK, 16 bytes of overhead; plugins/channels/radio/radio.cpp).
  const auto power = [](double d, double walls_db) { return 0 - 40 - 10 * 2.7 * std::log10(d) - walls_db; };
  const auto per = [](double dbm, std::size_t bytes) {
    const double ber = 0.5 * std::erfc(std::sqrt(std::pow(10.0, (dbm + 95) / 10)));
    return 1 - std::pow(1 - ber, 8.0 * (static_cast<double>(bytes) + 16));
  };
  enum : AgentId { a, b, c };

  const auto links = run_links("  - plugin: line_of_sight\n    wall_loss: 10\n");
  ASSERT_EQ(links.size(), 6u) << "no pair is filtered out";
  for (const auto& [pair, link] : links) {
    const auto [s, r] = pair;
    SCOPED_TRACE(std::to_string(s) + " -> " + std::to_string(r));
    EXPECT_EQ(link.delivered + link.dropped, 1000u);  // sent at steps 0 .. 999
    const bool ab = (s == a && r == b) || (s == b && r == a), bc = (s == b && r == c) || (s == c && r == b);
    const double expected = ab ? power(12, 20) : bc ? power(std::hypot(12.0, 12.0), 10) : power(12, 0);
    ASSERT_EQ(link.rssi.size(), 1u) << "static agents, no shadowing: one power per link";
    EXPECT_DOUBLE_EQ(*link.rssi.begin(), expected);
    const double p = per(expected, link.bytes);
    EXPECT_NEAR(static_cast<double>(link.dropped) / 1000, p, 4 * std::sqrt(p * (1 - p) / 1000) + 1e-9);
    if (ab) {
      EXPECT_GT(p, 0.2) << "20 dB less makes the link between a and b lossy";
      EXPECT_LT(p, 0.95);
    }
  }
  EXPECT_EQ(links.at({a, c}).dropped, 0u) << "in sight: a clean link";

  // Without wall_loss a wall blocks: a and b never hear each other, nor b and c; a and c as before.
  const auto blocked = run_links("  - plugin: line_of_sight\n");
  EXPECT_EQ(blocked.count({a, b}) + blocked.count({b, a}) + blocked.count({b, c}) + blocked.count({c, b}), 0u);
  EXPECT_EQ(blocked.at({a, c}).delivered, 1000u);
  EXPECT_DOUBLE_EQ(*blocked.at({a, c}).rssi.begin(), power(12, 0));
}

TEST(ChannelRuns, TheTraceHasEveryEventAndItsSummaryAgreesWithTheStats) {
  const WorldConfig world = parse_world(beacon_world("  - plugin: range\n  - plugin: drop\n    probability: 0.25\n"), "trace.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  engine.keep_message_events(true);
  const std::string path = ::testing::TempDir() + "/ascari-trace.csv";
  {
    TraceWriter trace(path, engine.database(), engine.message_stats(), world.time_step);
    for (int k = 0; k < 150; ++k) {
      engine.step();
      trace.write(engine.message_events());
    }
  }
  const MessageStats& s = engine.message_stats();
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::uint64_t sent = 0, delivered = 0, dropped = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = csv_fields(line);
    ASSERT_EQ(f.size(), 14u) << line;
    EXPECT_EQ(f[13], "") << "no stage sets an RSSI";
    EXPECT_EQ(f[4], "beacon");
    if (f[2] == "sent") ++sent;
    if (f[2] == "delivered") {
      ++delivered;
      EXPECT_GE(std::stod(f[9]), 0.01);
      EXPECT_LE(std::stod(f[12]), 6.0) << "within range: the largest radius is 6 m";
    }
    if (f[2] == "sent") {
      EXPECT_EQ(f[12], "");
    }
    if (f[2] == "dropped") {
      ++dropped;
      EXPECT_EQ(f[10], "1:drop");
      EXPECT_EQ(f[11], "random loss");
      EXPECT_LE(std::stod(f[12]), 6.0);
    }
  }
  EXPECT_EQ(sent, s.sent);
  EXPECT_EQ(delivered, s.delivered);
  EXPECT_EQ(dropped, s.dropped);
  std::ifstream again(path);
  const std::string summary = summarise_trace(again, "t.csv", {0.5, 3});
  EXPECT_NE(summary.find(fmt::format("t.csv: {} messages sent; {} (message, receiver) pairs: {} delivered", s.sent, s.delivered + s.dropped,
                                     s.delivered)),
            std::string::npos)
      << summary;
  EXPECT_NE(summary.find("1:drop"), std::string::npos) << summary;
  EXPECT_NE(summary.find("[1, 1.5) s"), std::string::npos) << summary;
  EXPECT_NE(summary.find("links (sender -> receiver), 3 lowest delivery ratio first"), std::string::npos) << summary;
  EXPECT_NE(summary.find("by distance (bins of 1 m):\n  [0, 1) m"), std::string::npos) << summary;
  EXPECT_EQ(summary.find("[6, 7) m"), std::string::npos) << "nothing beyond range" << summary;

  std::istringstream bad("time,step,event,message,topic,type,sender,receiver,bytes,delay,stage,reason,distance,rssi\n0,0,sent,0,t\n");
  try {
    summarise_trace(bad, "bad.csv", {});
    FAIL() << "a short line was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "bad.csv:2: expected 14 fields, got 5");
  }
}

// The figure of docs/communication.md ("What radio does to a link"): configs/radio-link.yaml
// without shadowing at 60 m delivers what the formula says, 70 %.
TEST(ChannelRuns, TheRadioLinkConfigDeliversWhatTheFormulaSays) {
  std::ifstream file(std::string(ASCARI_TEST_DATA_DIR) + "/../configs/radio-link.yaml");
  std::stringstream text;
  text << file.rdbuf();
  std::string yaml = text.str();
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"DISTANCE: 50", "DISTANCE: 60"}, {"shadowing: 4", "shadowing: 0"}}) {
    ASSERT_NE(yaml.find(from), std::string::npos) << from;
    yaml.replace(yaml.find(from), from.size(), to);
  }
  const WorldConfig world = parse_world(yaml, "radio-link.yaml", {});
  PluginLoader p = plugins();
  Engine engine(world, p, 1);
  while (engine.database().time() < 10.0 - 1e-9) engine.step();
  const MessageStats& s = engine.message_stats();
  const double pairs = static_cast<double>(s.delivered + s.dropped);
  ASSERT_GT(pairs, 1900.0);
  const double snr = std::pow(10.0, (55.0 - 27.0 * std::log10(60.0)) / 10.0);
  const double bits = 8.0 * (41 + 16);
  const double expected = std::pow(1.0 - 0.5 * std::erfc(std::sqrt(snr)), bits);
  EXPECT_NEAR(expected, 0.70, 0.005) << "the number the docs give";
  EXPECT_NEAR(static_cast<double>(s.delivered) / pairs, expected, 4 * std::sqrt(expected * (1 - expected) / pairs));
}

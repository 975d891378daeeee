// Messages through the whole engine: delivery timing, addressing, ordering, statistics and
// type safety, with agents as threads and as processes; what a receiver learns of the link
// (Reception) on both paths.
#include "digest.hpp"
#include "engine.hpp"
#include "frame_buffer.hpp"
#include "frame_codec.hpp"
#include "mail_frames.hpp"
#include "process.hpp"

#include <ascari/transceiver.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>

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
  const test::ProcessResult r = test::run_with_agent_processes(config, {"--quiet", "--stats", processes_stats}, {"t_1", "t_2,t_4"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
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

// ---------------------------------------------------------------------------------------
// What the receiver learns: the sender's offset, the receiver's heading and the radio's RSSI,
// from the states the channel saw when it routed the message.

namespace {

// a moves along x at 1 m/s from (3, 0); c sits at (0, 4) heading 0.5 rad; p at the origin has
// no theta; u has no position at all. A radio with no shadowing and no noise loses nothing
// and gives every placed receiver its RSSI.
std::string reception_world(const std::string& settings = "") {
  return "WORLD:\n  TIME_STEP: 0.01\n" + settings + R"(
  COMMUNICATION:
  - plugin: radio
    shadowing: 0
    noise_floor: -1000
    sensitivity: -1000
  BEHAVIORS:
  - name: mover
    states: [x, y, theta]
    control_commands: [heard, lag, order_ok]
    DYNAMIC_MAP: {x: '1', y: '0', theta: '0'}
  - name: talker
    states: [x, y, theta]
    control_commands: [heard, lag, order_ok]
    DYNAMIC_MAP: {x: '0', y: '0', theta: '0'}
  - name: point
    states: [x, y]
    control_commands: [heard, lag, order_ok]
    DYNAMIC_MAP: {x: '0', y: '0'}
  - name: blob
    states: [u]
    control_commands: [heard, lag, order_ok]
    DYNAMIC_MAP: {u: '0'}
  AGENTS:
  - {agent: a, BEHAVIOR: mover, CONTROLLER: )" ASCARI_TEST_PLUGIN_DIR R"(/chatter_law.so, INITIAL: {x: 3, y: 0, theta: 0}}
  - {agent: c, BEHAVIOR: talker, CONTROLLER: )" ASCARI_TEST_PLUGIN_DIR R"(/chatter_law.so, INITIAL: {x: 0, y: 4, theta: 0.5}, silent: true}
  - {agent: p, BEHAVIOR: point, CONTROLLER: )" ASCARI_TEST_PLUGIN_DIR R"(/chatter_law.so, INITIAL: {x: 0, y: 0}, silent: true}
  - {agent: u, BEHAVIOR: blob, CONTROLLER: )" ASCARI_TEST_PLUGIN_DIR R"(/chatter_law.so, INITIAL: {u: 0}, silent: true}
)";
}

// The radio's received power at d metres with its defaults (tx_power 0 dBm, reference_loss
// 40 dB at 1 m, exponent 2.7), as plugins/channels/radio/radio.cpp documents it.
double radio_rssi(double d) { return 0 - 40 - 10 * 2.7 * std::log10(std::max(d, 1.0)); }

bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

struct Ping {
  int k = 0;
  template <class Archive> void serialize(Archive& a) { a(k); }
};

// What transceivers are made from, without a control law.
class Endpoint final : public Communicator {
public:
  explicit Endpoint(MessagePort& port) : port_(&port) {}
  MessagePort& messages() override { return *port_; }

private:
  MessagePort* port_;
};

// One delivery as a receiver saw it, keyed by receiver and sending step.
using Heard = std::map<std::pair<std::string, std::uint64_t>, Reception>;

void expect_same(const Heard& a, const Heard& b) {
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [key, x] : a) {
    const auto it = b.find(key);
    ASSERT_NE(it, b.end()) << key.first << " at step " << key.second;
    const Reception& y = it->second;
    EXPECT_TRUE(same(x.dx, y.dx) && same(x.dy, y.dy) && same(x.receiver_heading, y.receiver_heading) && same(x.rssi, y.rssi))
        << key.first << " at step " << key.second << ": dx " << x.dx << " / " << y.dx << ", dy " << x.dy << " / " << y.dy
        << ", heading " << x.receiver_heading << " / " << y.receiver_heading << ", rssi " << x.rssi << " / " << y.rssi;
  }
}

// An agent process by hand, on a blocking socket: hosts `names`, answers every step with zero
// commands and keeps what was delivered, as the frames carried it.
Heard fake_agent_process(const std::string& config, const std::vector<std::string>& names, std::size_t commands, int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&to), sizeof to) != 0) {
    ::close(fd);
    ADD_FAILURE() << "cannot connect to the server";
    return {};
  }
  wire::FrameEncoder encoder;
  wire::FrameBuffer frames(wire::default_max_payload);
  const auto send = [&](wire::FrameType type, std::uint32_t sender, std::uint64_t step, const auto& payload) {
    const std::span<const std::uint8_t> frame = encoder.encode(type, sender, step, payload);
    for (std::size_t done = 0; done < frame.size();) {
      const ssize_t n = ::send(fd, frame.data() + done, frame.size() - done, MSG_NOSIGNAL);
      if (n <= 0) throw std::runtime_error("the server closed the connection");
      done += static_cast<std::size_t>(n);
    }
  };
  const auto receive = [&]() -> wire::Frame {
    for (;;) {
      if (std::optional<wire::Frame> frame = frames.next()) return *frame;
      const std::span<std::uint8_t> room = frames.space();
      const ssize_t n = ::recv(fd, room.data(), room.size(), 0);
      if (n <= 0) throw std::runtime_error("the server closed the connection");
      frames.filled(static_cast<std::size_t>(n));
    }
  };
  Heard heard;
  try {
    send(wire::FrameType::hello, 0, 0, wire::Hello{"agent", ASCARI_PLUGIN_ABI_VERSION, names, file_digest(config), ""});
    const wire::Frame reply = receive();
    if (reply.header.type != wire::FrameType::welcome) throw std::runtime_error("not welcome");
    wire::Welcome welcome;
    wire::decode_payload(reply.payload, welcome);
    wire::StepCommands answer;
    for (std::uint32_t id : welcome.agent_ids) answer.agents.push_back({id, std::vector<double>(commands, 0.0), {}, {}});
    for (;;) {
      const wire::Frame frame = receive();
      if (frame.header.type == wire::FrameType::shutdown) break;
      wire::StepState state;
      wire::decode_payload(frame.payload, state);
      for (std::size_t k = 0; k < state.agents.size(); ++k)
        for (const wire::Delivery& d : state.agents[k].inbox)
          heard[{names[k], static_cast<std::uint64_t>(std::llround(d.sent_at / 0.01))}] = {d.dx, d.dy, d.receiver_heading, d.rssi};
      send(wire::FrameType::step_commands, welcome.agent_ids.front(), frame.header.step, answer);
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "fake agent process: " << e.what();
  }
  ::close(fd);
  return heard;
}

// The router of the reception world, with what it is made from.
struct ReceptionRouter {
  const WorldConfig world = parse_world(reception_world(), "reception.yaml", {});
  PluginLoader plugins{{ASCARI_TEST_PLUGIN_DIR, ASCARI_PLUGIN_DIR}};
  StateDatabase database{world};
  const AgentDirectory directory{world.sender_names};
  TopicDirectory topics;
  MessageRouter router{world, database, directory, topics, ChannelChains(world, plugins)};
};

}  // namespace

// The router's side and the receiver's, agents as threads and as processes, at known
// positions: the same values, exactly, down to the control law's Message<T>.
TEST(Messaging, AReceiverLearnsTheOffsetHeadingAndRssiTheSameInThreadsAndProcesses) {
  ReceptionRouter r;
  const WorldConfig& world = r.world;
  StateDatabase& database = r.database;
  const AgentDirectory& directory = r.directory;
  TopicDirectory& topics = r.topics;
  MessageRouter& router = r.router;
  const std::size_t n = database.size();
  std::vector<Mailbox> mailboxes(n);
  std::vector<std::unique_ptr<MailboxPort>> ports;
  std::vector<std::unique_ptr<Endpoint>> endpoints;
  std::vector<std::unique_ptr<Transceiver<Ping>>> pings;
  for (std::uint32_t i = 0; i < n; ++i) {
    ports.push_back(std::make_unique<MailboxPort>(directory, topics, i, mailboxes[i]));
    endpoints.push_back(std::make_unique<Endpoint>(*ports[i]));
    pings.push_back(std::make_unique<Transceiver<Ping>>(*endpoints[i], "ping"));
  }
  // The other side of the frames: an agent process's own directories, ports and inboxes.
  const AgentDirectory their_directory(world.sender_names);
  TopicDirectory their_topics;
  std::vector<Mailbox> their_mailboxes(n);
  std::vector<InboxFiller> their_inboxes(n);
  std::vector<std::unique_ptr<MailboxPort>> their_ports;
  std::vector<std::unique_ptr<Endpoint>> their_endpoints;
  std::vector<std::unique_ptr<Receiver<Ping>>> their_pings;
  for (std::uint32_t i = 0; i < n; ++i) {
    their_ports.push_back(std::make_unique<MailboxPort>(their_directory, their_topics, i, their_mailboxes[i]));
    their_endpoints.push_back(std::make_unique<Endpoint>(*their_ports[i]));
    their_pings.push_back(std::make_unique<Receiver<Ping>>(*their_endpoints[i], "ping"));
  }

  pings[0]->send(Ping{7});  // a, at (3, 0), to everyone
  database.set_clock(1, 0.01);
  router.route(mailboxes, database, 0, 0.0);
  router.deliver(mailboxes, 1, 0.01);

  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  struct Expected {
    double dx, dy, heading, rssi;
  };
  const std::vector<Expected> expected = {
      {},                           // a does not hear itself
      {3, -4, 0.5, radio_rssi(5)},  // c at (0, 4), heading 0.5: a is 5 m away
      {3, 0, nan, radio_rssi(3)},   // p at the origin, no theta
      {nan, nan, nan, nan}};        // u, nowhere
  wire::FrameEncoder encoder;
  for (std::uint32_t r = 1; r < n; ++r) {
    SCOPED_TRACE(directory.name(r));
    // As an agent process gets it: through a step_state frame.
    wire::StepState out{0.01, {{r, {}, {}}}};
    for (const IncomingMessage& m : mailboxes[r].inbox.messages) to_frame(m, topics, out.agents[0].inbox.emplace_back());
    wire::StepState in;
    wire::decode_payload(encoder.encode(wire::FrameType::step_state, 0, 1, out).subspan(wire::header_size), in);
    for (wire::Delivery& d : in.agents[0].inbox) from_frame(std::move(d), their_topics, their_directory, their_inboxes[r]);
    their_inboxes[r].hand_over(their_mailboxes[r]);
    their_ports[r]->accept();
    const std::vector<Message<Ping>>& remote = their_pings[r]->receive();
    // As a thread gets it.
    ports[r]->accept();
    const std::vector<Message<Ping>>& local = pings[r]->receive();
    ASSERT_EQ(local.size(), 1u);
    ASSERT_EQ(remote.size(), 1u);
    for (const Message<Ping>* m : {&local[0], &remote[0]}) {
      EXPECT_EQ(m->data.k, 7);
      EXPECT_EQ(m->sender, "a");
      EXPECT_TRUE(same(m->dx, expected[r].dx)) << m->dx;
      EXPECT_TRUE(same(m->dy, expected[r].dy)) << m->dy;
      EXPECT_TRUE(same(m->receiver_heading, expected[r].heading)) << m->receiver_heading;
      EXPECT_TRUE(same(m->rssi, expected[r].rssi)) << m->rssi << " against " << expected[r].rssi;
      const double dx = expected[r].dx, dy = expected[r].dy;
      EXPECT_TRUE(same(m->distance(), std::sqrt(dx * dx + dy * dy))) << m->distance();
      EXPECT_TRUE(same(m->bearing(), std::atan2(dy, dx))) << m->bearing();
      EXPECT_TRUE(same(m->relative_bearing(), std::remainder(std::atan2(dy, dx) - expected[r].heading, 2 * std::numbers::pi)));
    }
  }
}

// What channels read packed, AgentStates::positions, is every view's x and y, NaN for an agent
// without them, at every step.
TEST(Messaging, TheChannelsSnapshotPacksEveryViewsPosition) {
  ReceptionRouter r;
  for (int step = 0; step < 2; ++step) {
    r.database.state(0)[0] += 1.5;  // a moves
    const AgentStates states = r.router.states_now(r.database);
    ASSERT_EQ(states.positions.size(), states.agents.size());
    for (std::size_t i = 0; i < states.agents.size(); ++i) {
      EXPECT_TRUE(same(states.positions[i].x, states.agents[i].x)) << i;
      EXPECT_TRUE(same(states.positions[i].y, states.agents[i].y)) << i;
    }
    EXPECT_EQ(states.positions[0].x, 3 + 1.5 * (step + 1));
    EXPECT_TRUE(std::isnan(states.positions[3].x) && std::isnan(states.positions[3].y)) << "u has no x, y";
  }
}

// deliver() may leave its deliveries to count_deliveries() (the engine counts them beside the
// control laws); if nobody counts them, the next route() does. The statistics are the same
// whichever way, and nothing is counted twice.
TEST(Messaging, DeliveriesCountedLaterOrByTheNextRouteCountTheSame) {
  const WorldConfig world = parse_world(reception_world(), "reception.yaml", {});
  PluginLoader plugins({ASCARI_TEST_PLUGIN_DIR, ASCARI_PLUGIN_DIR});
  enum class Way { now, later, by_the_next_route };
  const auto counts = [&](Way way) {
    StateDatabase database(world);
    const AgentDirectory directory(world.sender_names);
    TopicDirectory topics;
    MessageRouter router(world, database, directory, topics, ChannelChains(world, plugins));
    std::vector<Mailbox> mailboxes(database.size());
    std::vector<std::unique_ptr<MailboxPort>> ports;
    std::vector<std::unique_ptr<Endpoint>> endpoints;
    std::vector<std::unique_ptr<Transceiver<Ping>>> pings;
    for (std::uint32_t i = 0; i < database.size(); ++i) {
      ports.push_back(std::make_unique<MailboxPort>(directory, topics, i, mailboxes[i]));
      endpoints.push_back(std::make_unique<Endpoint>(*ports[i]));
      pings.push_back(std::make_unique<Transceiver<Ping>>(*endpoints[i], "ping"));
    }
    std::vector<std::string> lines;
    for (std::uint64_t k = 0; k < 3; ++k) {
      if (k > 0) {
        router.deliver(mailboxes, k, 0.01 * k, way == Way::now ? MessageRouter::Counting::now : MessageRouter::Counting::later);
        if (way == Way::later) router.count_deliveries();
        for (auto& port : ports) port->accept();
      }
      if (k < 2) pings[0]->send(Ping{7});
      database.set_clock(k + 1, 0.01 * (k + 1));
      router.route(mailboxes, database, k, 0.01 * k);
      const MessageStats& s = router.stats();
      const auto line = [](std::initializer_list<std::uint64_t> values) {
        std::string text;
        for (std::uint64_t v : values) text += std::to_string(v) + " ";
        return text;
      };
      lines.push_back("after step " + std::to_string(k) + ": delivered, in flight, bytes " +
                      line({s.delivered, s.in_flight, s.bytes_delivered}));
      for (const AgentMessageStats& a : s.agents) lines.push_back("agent: delivered, received, bytes " + line({a.delivered, a.received, a.bytes_received}));
      for (const auto& [steps, count] : s.delay_steps) lines.push_back("delay " + line({steps, count}));
    }
    return lines;
  };
  const std::vector<std::string> now = counts(Way::now);
  // a's two broadcasts reach c, p and u (as in the test above), each one step later.
  EXPECT_NE(std::find(now.begin(), now.end(), "delay 1 6 "), now.end());
  EXPECT_EQ(counts(Way::later), now);
  EXPECT_EQ(counts(Way::by_the_next_route), now);
}

// The positions are those after the sending step's integration (the paper's Figure 3:
// integrate, update the filter, forward): a moves 1 m/s, so a message it sent at step k is
// measured with a at x = 3 + 0.01 (k + 1). The same, value for value, when the receivers run
// in an agent process.
TEST(Messaging, TheLinkIsMeasuredAfterTheSendingStepsIntegrationInThreadsAndProcesses) {
  World threads(reception_world("  DURATION: 0.3\n"));
  threads.engine->keep_message_events(true);
  Heard in_threads;
  for (int k = 0; k < 30; ++k) {
    threads.engine->step();
    for (const MessageEvent& e : threads.engine->message_events())
      if (e.kind == MessageEvent::Kind::delivered) in_threads[{threads.engine->directory().name(e.receiver), e.sent_step}] = e.reception;
  }
  ASSERT_EQ(in_threads.size(), 3u * 29);  // sent at steps 0 .. 28, delivered at 1 .. 29
  for (const auto& [key, link] : in_threads) {
    const auto& [receiver, k] = key;
    SCOPED_TRACE(receiver + " at step " + std::to_string(k));
    const double x = 3 + 0.01 * static_cast<double>(k + 1);
    if (receiver == "c") {
      EXPECT_NEAR(link.dx, x, 1e-12);
      EXPECT_EQ(link.dy, -4.0);
      EXPECT_EQ(link.receiver_heading, 0.5);
      EXPECT_NEAR(link.rssi, radio_rssi(std::hypot(x, 4)), 1e-9);
      EXPECT_NEAR(link.bearing(), std::atan2(-4, x), 1e-12);
    } else if (receiver == "p") {
      EXPECT_NEAR(link.dx, x, 1e-12);
      EXPECT_EQ(link.dy, 0.0);
      EXPECT_TRUE(std::isnan(link.receiver_heading));
      EXPECT_TRUE(std::isnan(link.relative_bearing()));
      EXPECT_NEAR(link.rssi, radio_rssi(x), 1e-9);
    } else {
      EXPECT_EQ(receiver, "u");
      EXPECT_TRUE(std::isnan(link.dx) && std::isnan(link.dy) && std::isnan(link.distance()) && std::isnan(link.bearing()));
      EXPECT_TRUE(std::isnan(link.rssi)) << "the radio has no distance to compute a power from";
    }
  }

  const std::string config = test::temp_path("reception.yaml"), port_file = test::temp_path("reception-port");
  std::ofstream(config) << reception_world("  DURATION: 0.3\n");
  test::Process server({ASCARI_BIN_DIR "/ascari-server", config, "--quiet", "--port", "0", "--port-file", port_file, "--process-agents", "c,p,u"});
  const std::string port = test::wait_for_port_file(port_file);
  ASSERT_FALSE(port.empty());
  const Heard in_processes = fake_agent_process(config, {"c", "p", "u"}, 3, std::stoi(port));
  const test::ProcessResult r = server.wait();
  EXPECT_EQ(r.exit_code, 0) << r.err;
  expect_same(in_threads, in_processes);
}

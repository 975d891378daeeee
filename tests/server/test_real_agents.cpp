// Real agents (SIMULATED: 0) against a real ascari-server on loopback, with UDP sockets in the
// test playing the real agents and the localisation system: state reports drive the record and
// older ones are ignored; a silent agent is lost, then back; every kind of bad datagram is
// refused with a log line naming its source while the run goes on; messages cross between real
// and simulated agents through the channel chain, in lockstep with agent processes too; and the
// Python sender of docs/hardware.md produces exactly the server's bytes.
#include "frame_codec.hpp"
#include "process.hpp"
#include "record.hpp"

#include <ascari/transceiver.hpp>

#include <cereal/archives/binary.hpp>
#include <cereal/types/vector.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

using namespace ascari::test;
namespace wire = ascari::wire;
using namespace std::chrono_literals;

namespace {

const std::string server_bin = ASCARI_BIN_DIR "/ascari-server";
const std::string agent_bin = ASCARI_BIN_DIR "/ascari-agent";

// The bundled beacon's message (plugins/controllers/beacon/beacon.cpp), declared the same way,
// so that it has the same type tag: what a real agent running that law sends.
struct BeaconMessage {
  double x = 0, y = 0, theta = 0;
  std::uint64_t counter = 0;
  std::vector<std::uint8_t> padding;
  template <class Archive>
  void serialize(Archive& a) {
    a(x, y, theta, counter, padding);
  }
};

std::vector<std::uint8_t> bytes_of(const BeaconMessage& m) {
  std::ostringstream out;
  {
    cereal::BinaryOutputArchive archive(out);
    archive(m);
  }
  const std::string s = out.str();
  return {s.begin(), s.end()};
}

BeaconMessage beacon_of(const std::vector<std::uint8_t>& bytes) {
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  cereal::BinaryInputArchive archive(in);
  BeaconMessage m;
  archive(m);
  return m;
}

// A UDP socket on loopback: a real agent's ADDRESS, or a localisation system.
class Udp {
public:
  Udp() : fd_(socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0)) {
    sockaddr_in a = loopback(0);
    if (bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) ADD_FAILURE() << "cannot bind a UDP socket";
    socklen_t size = sizeof a;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &size);
    port_ = ntohs(a.sin_port);
  }
  ~Udp() { close(fd_); }
  Udp(const Udp&) = delete;
  Udp& operator=(const Udp&) = delete;

  std::uint16_t port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  void send(std::uint16_t port, std::span<const std::uint8_t> bytes) const {
    const sockaddr_in to = loopback(port);
    (void)sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
  template <class Payload>
  void send(std::uint16_t port, wire::FrameType type, const Payload& payload) {
    send(port, encoder_.encode(type, 0, 0, payload));
  }
  // Every datagram waiting, without waiting for more.
  std::vector<std::vector<std::uint8_t>> drain() const {
    std::vector<std::vector<std::uint8_t>> out;
    std::vector<std::uint8_t> buffer(70000);
    for (ssize_t n; (n = recv(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT)) >= 0;)
      out.emplace_back(buffer.begin(), buffer.begin() + n);
    return out;
  }

private:
  static sockaddr_in loopback(std::uint16_t port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    return a;
  }
  int fd_;
  std::uint16_t port_ = 0;
  wire::FrameEncoder encoder_;
};

// ascari-server with --port 0; its real-agent port has the number of the TCP port it took.
struct Server {
  std::unique_ptr<Process> process;
  std::uint16_t port = 0;
  Server(const std::string& config, const std::vector<std::string>& flags) {
    static int count = 0;
    const std::string port_file = temp_path("real-port-" + std::to_string(++count));
    std::vector<std::string> argv = {server_bin, config, "--port", "0", "--port-file", port_file};
    argv.insert(argv.end(), flags.begin(), flags.end());
    process = std::make_unique<Process>(argv);
    const std::string text = wait_for_port_file(port_file);
    if (!text.empty()) {
      port = static_cast<std::uint16_t>(std::stoi(text));
    } else {
      const ProcessResult r = process->wait(1s);
      ADD_FAILURE() << "ascari-server wrote no port file (exit " << r.exit_code << "): " << r.err;
    }
  }
  template <class Payload>
  void send(Udp& from, wire::FrameType type, const Payload& payload) const {
    from.send(port, type, payload);
  }
};

std::string write_config(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream(path) << text;
  return path;
}

const char* unicycle = R"(
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
)";
// A beacon whose `heard` state is its beacon_heard counter: with a time step of 1/128 s,
// Euler's heard + dt*((n - heard)/dt) is exactly n, so the record shows what it heard.
const char* beacon_bot = R"(
  - name: beacon_bot
    states: [x, y, theta, heard]
    control_commands: [v, w, beacon_sent, beacon_heard, beacon_heard_from, beacon_gaps]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w', heard: '(beacon_heard - heard)/dt'}
)";

// A real agent r1 and a simulated s driving to the origin.
std::string real_and_simulated(const std::string& settings) {
  return "WORLD:\n  TIME_STEP: 0.01\n" + settings + "  BEHAVIORS:" + unicycle + R"(
  AGENTS:
  - agent: r1
    BEHAVIOR: unicycle
    SIMULATED: 0
    INITIAL: {x: 0, y: 0, theta: 0}
  - agent: s
    BEHAVIOR: unicycle
    CONTROLLER: go_to_goal
    INITIAL: {x: 5, y: 5, theta: 0}
    goal: [0, 0]
)";
}

nlohmann::json real_agent(const nlohmann::json& stats, const std::string& name) {
  for (const auto& a : stats.at("real_agents").at("agents"))
    if (a.at("agent") == name) return a;
  ADD_FAILURE() << "no real agent " << name << " in the stats";
  return {};
}

nlohmann::json agent_messages(const nlohmann::json& stats, const std::string& name) {
  for (const auto& a : stats.at("agent_messages"))
    if (a.at("agent") == name) return a;
  ADD_FAILURE() << "no agent " << name << " in agent_messages";
  return {};
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The message datagrams a socket received, decoded (each must be exactly one message frame).
std::vector<wire::DirectMessage> messages_at(const Udp& socket) {
  std::vector<wire::DirectMessage> out;
  for (const auto& d : socket.drain()) {
    const wire::FrameHeader h = wire::decode_datagram(d);
    EXPECT_EQ(h.type, wire::FrameType::message);
    wire::decode_payload(std::span(d).subspan(wire::header_size), out.emplace_back());
  }
  return out;
}

}  // namespace

TEST(RealAgents, StateReportsDriveTheRecordAndOlderOnesAreIgnored) {
  const std::string config = write_config("reports.yaml", real_and_simulated("  DURATION: 2\n"));
  const std::string record = temp_path("reports.csv"), stats_file = temp_path("reports.json");
  Server server(config, {"--record", record, "--stats", stats_file});
  ASSERT_NE(server.port, 0);
  Udp tracker;
  std::set<std::pair<double, double>> reported = {{0, 0}};  // and the INITIAL state
  for (int k = 1; k <= 30; ++k) {
    server.send(tracker, wire::FrameType::state_report, wire::StateReport{"r1", k * 0.02, {k * 0.1, -k * 0.05, 0.5}});
    reported.insert({k * 0.1, -k * 0.05});
    // Older than the one just sent, as a datagram overtaken on the way would be.
    if (k % 3 == 0) server.send(tracker, wire::FrameType::state_report, wire::StateReport{"r1", k * 0.02 - 0.03, {1000, 1000, 0}});
    std::this_thread::sleep_for(20ms);
  }
  const ProcessResult r = server.process->wait(20s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("real agents r1: state reports and messages on UDP 127.0.0.1:" + std::to_string(server.port)), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("real agents in the world: running in real time (--rtf 1)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("agent 'r1': first state report, from " + tracker.address()), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("real agent r1: lost; 30 state reports taken, 10 ignored (out of order); lost 1 time"), std::string::npos) << r.out;

  const auto rows = read_record(record);
  ASSERT_EQ(rows.at("r1").size(), 201u);
  std::set<std::pair<double, double>> seen;
  double last_x = 0;
  for (const CsvRow& row : rows.at("r1")) {
    const std::pair<double, double> xy{row.at("x"), row.at("y")};
    EXPECT_TRUE(reported.contains(xy)) << "t = " << row.at("t") << ": " << xy.first << ", " << xy.second;
    EXPECT_GE(xy.first, last_x) << "t = " << row.at("t");
    last_x = xy.first;
    seen.insert(xy);
  }
  EXPECT_GE(seen.size(), 5u);  // the trajectory moved with the reports
  EXPECT_EQ(rows.at("r1").back().at("x"), 3.0);
  EXPECT_EQ(rows.at("r1").back().at("theta"), 0.5);
  EXPECT_LT(rows.at("s").back().at("x"), 5.0);  // the simulated agent is still integrated

  const nlohmann::json stats = nlohmann::json::parse(read_file(stats_file));
  const nlohmann::json r1 = real_agent(stats, "r1");
  EXPECT_EQ(r1.at("reports_taken"), 30);
  EXPECT_EQ(r1.at("reports_ignored"), 10);
  EXPECT_EQ(r1.at("times_lost"), 1);  // 0.5 s after the last report
  EXPECT_EQ(stats.at("real_agents").at("datagrams_refused"), 0);
}

TEST(RealAgents, AnAgentThatStopsReportingIsLostThenBack) {
  const std::string config = write_config("lost.yaml", real_and_simulated("  DURATION: 1.8\n  STATE_TIMEOUT: 0.25\n"));
  const std::string record = temp_path("lost.csv"), stats_file = temp_path("lost.json");
  Server server(config, {"--record", record, "--stats", stats_file, "--quiet"});
  ASSERT_NE(server.port, 0);
  Udp tracker;
  auto report_for = [&](std::chrono::milliseconds how_long, double x) {
    for (const auto until = std::chrono::steady_clock::now() + how_long; std::chrono::steady_clock::now() < until;) {
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
      server.send(tracker, wire::FrameType::state_report, wire::StateReport{"r1", t, {x, 0, 0}});
      std::this_thread::sleep_for(20ms);
    }
  };
  report_for(200ms, 1.0);
  std::this_thread::sleep_for(700ms);
  report_for(200ms, 2.0);
  const ProcessResult r = server.process->wait(20s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Lost in the gap, back, and lost again when the reports end before the run.
  EXPECT_EQ(count_of(r.err, "agent 'r1' lost: no state report for 0.25 s"), 2u) << r.err;
  EXPECT_EQ(count_of(r.err, "agent 'r1' back: state reports resumed after "), 1u) << r.err;
  EXPECT_NE(r.err.find("; its last state is kept"), std::string::npos) << r.err;
  const nlohmann::json r1 = real_agent(nlohmann::json::parse(read_file(stats_file)), "r1");
  EXPECT_EQ(r1.at("times_lost"), 2);
  EXPECT_EQ(r1.at("status"), "lost");
  const auto rows = read_record(record);
  EXPECT_EQ(rows.at("r1").back().at("x"), 2.0);  // the last state, kept while lost
}

TEST(RealAgents, BadDatagramsAreRefusedAndLoggedWhileTheRunGoesOn) {
  const std::string config = write_config("bad.yaml", real_and_simulated("  DURATION: 1\n"));
  const std::string record = temp_path("bad.csv"), stats_file = temp_path("bad.json");
  Server server(config, {"--record", record, "--stats", stats_file, "--quiet"});
  ASSERT_NE(server.port, 0);
  wire::FrameEncoder encoder;
  auto frame = [&](wire::FrameType type, const auto& payload) {
    const auto f = encoder.encode(type, 0, 0, payload);
    return std::vector<std::uint8_t>(f.begin(), f.end());
  };
  const std::vector<std::uint8_t> good = frame(wire::FrameType::state_report, wire::StateReport{"r1", 1, {1, 2, 3}});
  auto patched = [&](std::size_t at, std::vector<std::uint8_t> bytes) {
    std::vector<std::uint8_t> d = good;
    std::copy(bytes.begin(), bytes.end(), d.begin() + static_cast<std::ptrdiff_t>(at));
    return d;
  };
  std::vector<std::uint8_t> truncated(good.begin(), good.end() - 3), trailing = good;
  trailing.push_back(0);
  std::vector<std::uint8_t> undecodable(wire::header_size + 5, 0xff);  // a payload too short for a name's length
  wire::encode_header({wire::protocol_version, wire::FrameType::state_report, 0, 0, 5},
                      std::span<std::uint8_t, wire::header_size>(undecodable.data(), wire::header_size));
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  const wire::DirectMessage message{"r1", "beacon", 1, "T", true, {}, 0, {1, 2}};
  wire::DirectMessage to_ghost = message, from_ghost = message, from_simulated = message;
  to_ghost.broadcast = false;
  to_ghost.to = {"s", "ghost"};
  from_ghost.sender = "ghost";
  from_simulated.sender = "s";
  struct Bad {
    std::vector<std::uint8_t> datagram;
    std::string kind, reason;
  };
  const std::vector<Bad> bad = {
      {{'h', 'e', 'l', 'l', 'o'}, "bad frame", "a datagram of 5 bytes, shorter than the 24-byte frame header"},
      {patched(0, {'X'}), "bad frame", "not the ASCARI protocol (bad magic bytes)"},
      {patched(4, {9}), "bad frame", "protocol version 9, this side speaks version 2"},
      {patched(6, {42}), "bad frame", "unknown frame type 42"},
      {patched(12, {0, 0, 16, 0}), "bad frame", "frame of 1048576 bytes is over the limit of 65483"},
      {truncated, "bad frame", "truncated: the header announces"},
      {trailing, "bad frame", "bytes after the frame: the header announces"},
      {undecodable, "bad frame", "payload does not decode"},
      {frame(wire::FrameType::hello, wire::Hello{}), "wrong type", "a hello frame; this port takes state_report and message frames"},
      {frame(wire::FrameType::state_report, wire::StateReport{"ghost", 1, {1, 2, 3}}), "unknown agent",
       "a state report for 'ghost', who is not an agent of the world"},
      {frame(wire::FrameType::state_report, wire::StateReport{"s", 1, {1, 2, 3}}), "simulated agent",
       "a state report for 's', a simulated agent"},
      {frame(wire::FrameType::state_report, wire::StateReport{"r1", 1, {1, 2}}), "wrong state size",
       "a state report for 'r1' with 2 values; its behaviour has 3 states (x, y, theta)"},
      {frame(wire::FrameType::state_report, wire::StateReport{"r1", 1, {1, nan, 3}}), "non-finite value",
       "a state report for 'r1' with a non-finite state 'y'"},
      {frame(wire::FrameType::state_report, wire::StateReport{"r1", inf, {1, 2, 3}}), "non-finite value",
       "a state report for 'r1' with a non-finite time"},
      {frame(wire::FrameType::message, from_ghost), "unknown agent", "a message from 'ghost', who is not an agent of the world"},
      {frame(wire::FrameType::message, from_simulated), "simulated agent", "a message from 's', a simulated agent"},
      {frame(wire::FrameType::message, to_ghost), "unknown receiver", "a message from 'r1' on topic 'beacon': no agent 'ghost' to send to"},
  };
  std::vector<std::unique_ptr<Udp>> sources;
  for (const Bad& b : bad) {
    sources.push_back(std::make_unique<Udp>());  // a source of its own, so that each is logged
    sources.back()->send(server.port, b.datagram);
  }
  Udp flood;
  for (int k = 0; k < 250; ++k) {
    flood.send(server.port, std::vector<std::uint8_t>(30, 0xff));
    // Within what the kernel buffers between two steps (some 250 small datagrams by default).
    if (k % 50 == 49) std::this_thread::sleep_for(30ms);
  }
  Udp tracker;
  tracker.send(server.port, good);  // still heard after all that

  const ProcessResult r = server.process->wait(20s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (std::size_t k = 0; k < bad.size(); ++k) {
    const std::string line = "refused a datagram from " + sources[k]->address() + " (step ";
    const std::size_t at = r.err.find(line);
    ASSERT_NE(at, std::string::npos) << bad[k].reason << "\n" << r.err;
    EXPECT_EQ(r.err.substr(r.err.find("): ", at) + 3, bad[k].reason.size()), bad[k].reason) << r.err;
  }
  // A flood from one source: its first datagram, then every 100th, is logged.
  EXPECT_EQ(count_of(r.err, "refused a datagram from " + flood.address()), 3u) << r.err;
  EXPECT_NE(r.err.find("(201 such from there so far; every 100th is logged)"), std::string::npos) << r.err;

  const nlohmann::json stats = nlohmann::json::parse(read_file(stats_file));
  const nlohmann::json& real = stats.at("real_agents");
  EXPECT_EQ(real.at("datagrams_refused"), bad.size() + 250);
  std::map<std::string, int> kinds;
  for (const Bad& b : bad) ++kinds[b.kind];
  kinds["bad frame"] += 250;
  for (const auto& [kind, n] : kinds) EXPECT_EQ(real.at("refused").at(kind), n) << kind;
  EXPECT_EQ(real_agent(stats, "r1").at("reports_taken"), 1);
  EXPECT_EQ(read_record(record).at("r1").back().at("y"), 2.0);
}

TEST(RealAgents, MessagesCrossBetweenRealAndSimulatedAgentsThroughTheChain) {
  Udp r1, r2;  // r3 has no ADDRESS
  const std::string config = write_config("messages.yaml", std::string(R"(
WORLD:
  dt: 0.0078125
  TIME_STEP: dt
  DURATION: 2
  COMMUNICATION:
  - plugin: range
  BEHAVIORS:)") + unicycle + beacon_bot + R"(
  AGENTS:
  - agent: r1
    BEHAVIOR: unicycle
    SIMULATED: 0
    ADDRESS: )" + r1.address() + R"(
    COMMUNICATION_AREA: circle(5)
    INITIAL: {x: 0, y: 0, theta: 0}
  - agent: r2
    BEHAVIOR: unicycle
    SIMULATED: 0
    ADDRESS: )" + r2.address() + R"(
    COMMUNICATION_AREA: circle(5)
    INITIAL: {x: 0, y: 1, theta: 0}
  - agent: r3
    BEHAVIOR: unicycle
    SIMULATED: 0
    COMMUNICATION_AREA: circle(5)
    INITIAL: {x: 0, y: -1, theta: 0}
  - agent: b
    COUNT: 2
    BEHAVIOR: beacon_bot
    CONTROLLER: beacon
    COMMUNICATION_AREA: circle(5)
    INITIAL: {x: '1 + 49*i', y: 0, theta: 0, heard: 0}
)");
  const std::string record = temp_path("messages.csv"), stats_file = temp_path("messages.json");
  Server server(config, {"--record", record, "--stats", stats_file, "--quiet"});
  ASSERT_NE(server.port, 0);

  const ascari::TypeTag tag = ascari::detail::type_tag<BeaconMessage>();
  std::uint64_t counter = 0;
  auto send = [&](std::vector<std::string> to) {
    const BeaconMessage m{0, 0, 0, counter++, {}};
    server.send(r1, wire::FrameType::message, wire::DirectMessage{"r1", "beacon", tag.hash, tag.name, to.empty(), to, 0, bytes_of(m)});
    std::this_thread::sleep_for(30ms);
  };
  for (int k = 0; k < 10; ++k) send({});  // broadcasts: b_0 is in range; r2 and r3 hear r1 directly, not here
  send({"b_0"});
  send({"r2"});   // a real receiver: not the server's to deliver, not a drop
  send({"b_1"});  // out of range: a drop by range
  const ProcessResult r = server.process->wait(20s);
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const auto rows = read_record(record);
  EXPECT_EQ(rows.at("b_0").back().at("heard"), 11.0);
  EXPECT_EQ(rows.at("b_1").back().at("heard"), 0.0);
  const nlohmann::json stats = nlohmann::json::parse(read_file(stats_file));
  const nlohmann::json from_r1 = agent_messages(stats, "r1");
  EXPECT_EQ(from_r1.at("sent"), 13);
  EXPECT_EQ(from_r1.at("delivered"), 11);
  EXPECT_EQ(from_r1.at("dropped"), 1);
  EXPECT_EQ(stats.at("messages_dropped"), 1);
  EXPECT_EQ(stats.at("channel_stages").at(0).at("reasons").at("filtered"), 1);
  EXPECT_EQ(real_agent(stats, "r1").at("messages_in"), 13);

  // b_0's broadcasts reach the three real agents in range; r1 and r2 get them as datagrams.
  const std::uint64_t b0_sent = agent_messages(stats, "b_0").at("sent");
  ASSERT_GT(b0_sent, 10u);
  for (const auto& [name, socket] : {std::pair<std::string, Udp*>{"r1", &r1}, {"r2", &r2}}) {
    const std::vector<wire::DirectMessage> got = messages_at(*socket);
    EXPECT_EQ(got.size(), agent_messages(stats, name).at("received")) << name;
    EXPECT_EQ(got.size(), real_agent(stats, name).at("messages_out")) << name;
    EXPECT_GE(got.size() + 1, b0_sent) << name;  // the last one may still have been in flight
    for (std::size_t k = 0; k < got.size(); ++k) {
      const wire::DirectMessage& m = got[k];
      EXPECT_EQ(m.sender, "b_0") << name;  // never r1's own messages back, nor b_1 (out of range)
      EXPECT_EQ(m.topic, "beacon");
      EXPECT_EQ(m.type_hash, tag.hash);
      EXPECT_EQ(m.type_name, tag.name);
      EXPECT_FALSE(m.broadcast);
      EXPECT_EQ(m.to, std::vector<std::string>{name});
      const BeaconMessage b = beacon_of(m.bytes);
      EXPECT_EQ(b.x, 1.0);
      EXPECT_EQ(b.y, 0.0);
      EXPECT_EQ(b.counter, k);
    }
  }
  const nlohmann::json r3 = real_agent(stats, "r3");
  EXPECT_EQ(r3.at("undeliverable"), agent_messages(stats, "r3").at("received"));
  EXPECT_GT(r3.at("undeliverable"), 0);
  EXPECT_EQ(count_of(r.err, "agent 'r3' has no ADDRESS: the messages simulated agents send it are not delivered (the first from 'b_0'"),
            1u)
      << r.err;
}

TEST(RealAgents, AnAgentProcessAndARealAgentShareAWorld) {
  Udp r1;
  const std::string config = write_config("mixed.yaml", std::string(R"(
WORLD:
  dt: 0.0078125
  TIME_STEP: dt
  DURATION: 1.5
  BEHAVIORS:)") + unicycle + beacon_bot + R"(
  AGENTS:
  - agent: p
    BEHAVIOR: beacon_bot
    CONTROLLER: beacon
    PROCESS: process
    INITIAL: {x: 1, y: 0, theta: 0, heard: 0}
    v: 0.5
  - agent: r1
    BEHAVIOR: unicycle
    SIMULATED: 0
    ADDRESS: )" + r1.address() + R"(
    INITIAL: {x: 0, y: 0, theta: 0}
)");
  const std::string record = temp_path("mixed.csv"), stats_file = temp_path("mixed.json");
  Server server(config, {"--record", record, "--stats", stats_file, "--quiet"});
  ASSERT_NE(server.port, 0);
  Process agent({agent_bin, config, "--agent", "p", "--server", "127.0.0.1:" + std::to_string(server.port)});
  const ascari::TypeTag tag = ascari::detail::type_tag<BeaconMessage>();
  for (std::uint64_t k = 0; k < 5; ++k) {
    server.send(r1, wire::FrameType::state_report, wire::StateReport{"r1", 0.1 * static_cast<double>(k), {-0.1 * static_cast<double>(k), 0, 0}});
    server.send(r1, wire::FrameType::message, wire::DirectMessage{"r1", "beacon", tag.hash, tag.name, true, {}, 0, bytes_of({0, 0, 0, k, {}})});
    std::this_thread::sleep_for(40ms);
  }
  const ProcessResult r = server.process->wait(20s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(agent.wait(10s).exit_code, 0);

  const auto rows = read_record(record);
  EXPECT_EQ(rows.at("p").back().at("heard"), 5.0);
  EXPECT_NEAR(rows.at("p").back().at("x"), 1 + 0.5 * 1.5, 0.02);  // integrated, in lockstep
  EXPECT_EQ(rows.at("r1").back().at("x"), -0.4);                   // as reported
  const nlohmann::json stats = nlohmann::json::parse(read_file(stats_file));
  const std::vector<wire::DirectMessage> got = messages_at(r1);
  EXPECT_EQ(got.size(), real_agent(stats, "r1").at("messages_out"));
  EXPECT_GE(got.size(), 10u);  // p broadcasts every 0.1 s
  for (const wire::DirectMessage& m : got) EXPECT_EQ(m.sender, "p");
}

TEST(RealAgents, AreNeverAgentProcesses) {
  const std::string config = write_config("never-processes.yaml", real_and_simulated(""));
  const ProcessResult named = run({server_bin, config, "--process-agents", "s,r1", "--check"});
  EXPECT_EQ(named.exit_code, 2);
  EXPECT_NE(named.err.find("agent 'r1' is a real agent (SIMULATED: 0): its own process reports its state, it does not run in lockstep"),
            std::string::npos)
      << named.err;
  // "all" is every simulated agent: only s is waited for.
  const ProcessResult all = run({server_bin, config, "--process-agents", "all", "--port", "0", "--connect-timeout", "0.2", "--quiet"});
  EXPECT_EQ(all.exit_code, 1);
  EXPECT_NE(all.err.find("agent processes did not connect within 0.2 s: s\n"), std::string::npos) << all.err;
}

TEST(RealAgents, ThePythonSenderOfHardwareMdSendsTheServersBytes) {
  const std::string python = "/usr/bin/python3";
  if (access(python.c_str(), X_OK) != 0) GTEST_SKIP() << "no " << python;
  // The example as the documentation prints it: the python block after its heading.
  const std::string doc = read_file(ASCARI_TEST_DATA_DIR "/../docs/hardware.md");
  const std::size_t section = doc.find("## Bringing in poses from an external localisation system");
  ASSERT_NE(section, std::string::npos);
  const std::size_t begin = doc.find("```python\n", section);
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = doc.find("```\n", begin + 10);
  const std::string script = write_config("send_pose.py", doc.substr(begin + 10, end - begin - 10));

  // Byte for byte what the server's own encoder makes of the same report.
  Udp listener;
  const ProcessResult one = run({python, script, "127.0.0.1", std::to_string(listener.port()), "r1", "1"});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto datagrams = listener.drain();
  ASSERT_EQ(datagrams.size(), 1u);
  const wire::FrameHeader h = wire::decode_datagram(datagrams[0]);
  EXPECT_EQ(h.type, wire::FrameType::state_report);
  wire::StateReport report;
  wire::decode_payload(std::span(datagrams[0]).subspan(wire::header_size), report);
  EXPECT_EQ(report.agent, "r1");
  ASSERT_EQ(report.state.size(), 3u);
  wire::FrameEncoder encoder;
  const auto expected = encoder.encode(wire::FrameType::state_report, 0, 0, report);
  EXPECT_EQ(datagrams[0], std::vector<std::uint8_t>(expected.begin(), expected.end()));

  // And the server takes them.
  const std::string config = write_config("python.yaml", real_and_simulated("  DURATION: 1\n"));
  const std::string record = temp_path("python.csv"), stats_file = temp_path("python.json");
  Server server(config, {"--record", record, "--stats", stats_file, "--quiet"});
  ASSERT_NE(server.port, 0);
  const ProcessResult sender = run({python, script, "127.0.0.1", std::to_string(server.port), "r1", "20"});
  EXPECT_EQ(sender.exit_code, 0) << sender.err;
  const ProcessResult r = server.process->wait(20s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json stats = nlohmann::json::parse(read_file(stats_file));
  EXPECT_EQ(real_agent(stats, "r1").at("reports_taken"), 20);
  EXPECT_EQ(stats.at("real_agents").at("datagrams_refused"), 0);
  const CsvRow& last = read_record(record).at("r1").back();
  EXPECT_NEAR(std::hypot(last.at("x"), last.at("y")), 1.0, 1e-9);  // the example's circle of 1 m
}

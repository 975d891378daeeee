// Real agents (SIMULATED: 0) in direct mode: ascari-agent processes on loopback, no server,
// the unchanged beacon control law exchanging messages over UDP between their ADDRESSes, each
// on an emulated robot. Their records show what they heard.
#include "frame_codec.hpp"
#include "process.hpp"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace ascari;
using namespace ascari::test;

namespace {

const std::string agent_bin = std::string(ASCARI_BIN_DIR) + "/ascari-agent";

void send_udp(int port, const std::vector<std::uint8_t>& bytes) {
  const int s = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  sendto(s, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
  close(s);
}

// Two real beacons, r1 and r2, 3 m apart, and r3 with no ADDRESS. CONTROL_PERIOD 0.02 s,
// a beacon each 0.1 s.
std::string real_world(int port1, int port2, const std::string& extra_agent = "") {
  const std::string path = temp_path("direct.yaml");
  std::ofstream(path) << R"(
WORLD:
  TIME_STEP: 0.01
  CONTROL_PERIOD: 0.02
  BEHAVIORS:
  - name: beacon_bot
    states: [x, y, theta]
    control_commands: [v, w, beacon_sent, beacon_heard, beacon_heard_from, beacon_gaps]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: r1
    SIMULATED: 0
    ADDRESS: 127.0.0.1:)" << port1 << R"(
    BEHAVIOR: beacon_bot
    CONTROLLER: beacon
    INITIAL: {x: 0, y: 0, theta: 0}
    v: 0.5
  - agent: r2
    SIMULATED: 0
    ADDRESS: 127.0.0.1:)" << port2 << R"(
    BEHAVIOR: beacon_bot
    CONTROLLER: beacon
    INITIAL: {x: 3, y: 0, theta: 0}
)" << extra_agent;
  return path;
}

struct RecordRow {
  std::vector<double> values;  // t, x, y, theta, v, w, sent, heard, heard_from, gaps
};

std::vector<RecordRow> read_record(const std::string& path) {
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,x,y,theta,v,w,beacon_sent,beacon_heard,beacon_heard_from,beacon_gaps");
  std::vector<RecordRow> rows;
  while (std::getline(in, line)) {
    RecordRow& r = rows.emplace_back();
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) r.values.push_back(std::stod(cell));
  }
  return rows;
}
enum { t = 0, x = 1, sent = 6, heard = 7, heard_from = 8, gaps = 9 };

}  // namespace

TEST(DirectLinks, TwoRealAgentsHearEachOtherWithNoServer) {
  const int p1 = free_udp_port(), p2 = free_udp_port();
  const std::string config = real_world(p1, p2);
  const std::string rec1 = temp_path("r1.csv"), rec2 = temp_path("r2.csv");
  Process a({agent_bin, config, "--agent", "r1", "--duration", "1.5", "--record", rec1});
  Process b({agent_bin, config, "--agent", "r2", "--duration", "1.5", "--record", rec2});
  const ProcessResult ra = a.wait(std::chrono::seconds(10)), rb = b.wait(std::chrono::seconds(10));
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  EXPECT_NE(ra.err.find("real agent, receiving messages at UDP port " + std::to_string(p1)), std::string::npos) << ra.err;

  const std::vector<RecordRow> r1 = read_record(rec1), r2 = read_record(rec2);
  // 1.5 s at 0.02 s: 75 control steps, at the real-time clock.
  ASSERT_EQ(r1.size(), 75u);
  EXPECT_DOUBLE_EQ(r1.back().values[t], 74 * 0.02);
  // The emulated robot moved as the behaviour says: v = 0.5 m/s for 74 periods.
  EXPECT_NEAR(r1.back().values[x], 0.5 * 74 * 0.02, 1e-9);
  for (const auto* rows : {&r1, &r2}) {
    const RecordRow& last = rows->back();
    EXPECT_EQ(last.values[sent], 15) << "a beacon each 0.1 s for 1.5 s";
    // The two processes start a few ms apart: the other's first beacon may go out before this
    // one listens (then its counter 1 comes first: one gap), and its last after this one stopped.
    EXPECT_GE(last.values[heard], 13);
    EXPECT_LE(last.values[heard], 15);
    EXPECT_EQ(last.values[heard_from], 1) << "each hears the other, and only the other";
    EXPECT_LE(last.values[gaps], 1) << "loopback loses nothing and keeps the order";
    EXPECT_GE(last.values[heard] + last.values[gaps], 14);
  }
}

TEST(DirectLinks, GarbageAtARealAgentsAddressIsRefusedAndItRunsOn) {
  const int p1 = free_udp_port(), p2 = free_udp_port();
  const std::string config = real_world(p1, p2, R"(  - agent: r3
    SIMULATED: 0
    BEHAVIOR: beacon_bot
    INITIAL: {x: 9, y: 0, theta: 0}
)");
  const std::string rec = temp_path("r1.csv");
  Process a({agent_bin, config, "--agent", "r1", "--duration", "1", "--record", rec});
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  send_udp(p1, {'G', 'E', 'T', ' ', '/'});
  std::vector<std::uint8_t> header(wire::header_size);
  wire::encode_header({wire::protocol_version, wire::FrameType::state_report, 0, 0, 0}, std::span<std::uint8_t, wire::header_size>(header));
  send_udp(p1, header);
  wire::FrameEncoder encoder;
  const auto forged = encoder.encode(wire::FrameType::message, 0, 0, wire::DirectMessage{"intruder", "beacon", 1, "X", true, {}, 0, {}});
  send_udp(p1, std::vector<std::uint8_t>(forged.begin(), forged.end()));
  const ProcessResult r = a.wait(std::chrono::seconds(10));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("refused a datagram from 127.0.0.1:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("shorter than a frame header"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("a state_report frame, expected message"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("a message from 'intruder', who is not an agent of this world"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("agent 'r3' has no ADDRESS: messages to it are lost"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("3 datagrams refused"), std::string::npos) << r.err;
  EXPECT_EQ(read_record(rec).size(), 50u) << "it ran its whole duration";
}

TEST(DirectLinks, ARealAgentRunsAloneInItsProcess) {
  const std::string config = real_world(free_udp_port(), free_udp_port());
  const ProcessResult r = run({agent_bin, config, "--agent", "r1,r2", "--duration", "1"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("'r1' is a real agent (SIMULATED: 0): it runs alone in its process"), std::string::npos) << r.err;
}

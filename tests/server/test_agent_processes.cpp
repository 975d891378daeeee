// Agents as separate processes, with real ascari-server and ascari-agent processes on
// loopback: equivalence with thread mode, faults under each policy, and strangers on the port.
#include "frame_codec.hpp"
#include "process.hpp"
#include "record.hpp"

#include <ascari/plugin.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

using namespace ascari::test;
namespace wire = ascari::wire;

namespace {

const std::string server_bin = ASCARI_BIN_DIR "/ascari-server";
const std::string agent_bin = ASCARI_BIN_DIR "/ascari-agent";
const std::string launch_bin = ASCARI_BIN_DIR "/ascari-launch";

// Ten unicycles driving to goals; `extra` adds world keys.
std::string ten_robots(const std::string& name, const std::string& extra = "") {
  const std::string path = temp_path(name);
  std::ofstream(path) << "WORLD:\n  TIME_STEP: 0.01\n  SEED: 3\n" << extra << R"(
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: r
    COUNT: 10
    BEHAVIOR: unicycle
    CONTROLLER: go_to_goal
    INITIAL: {x: 'rand(-5, 5)', y: 'rand(-5, 5)', theta: 'rand(-3, 3)'}
    goal: ['rand(-5, 5)', 'rand(-5, 5)']
)";
  return path;
}

std::vector<std::string> robot_names(int n) {
  std::vector<std::string> out;
  for (int i = 0; i < n; ++i) out.push_back("r_" + std::to_string(i));
  return out;
}

// A server started with --port 0, whose port is read back from its port file.
struct Server {
  std::string port_file;
  std::unique_ptr<Process> process;
  std::string port;

  Server(const std::string& config, std::vector<std::string> flags) {
    static int count = 0;
    port_file = temp_path("port-" + std::to_string(++count));
    std::filesystem::remove(port_file);
    std::vector<std::string> argv = {server_bin, config, "--port", "0", "--port-file", port_file, "--quiet"};
    argv.insert(argv.end(), flags.begin(), flags.end());
    process = std::make_unique<Process>(argv);
    for (int k = 0; k < 500 && port.empty(); ++k) {
      std::ifstream in(port_file);
      std::getline(in, port);
      if (port.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  std::string address() const { return "127.0.0.1:" + port; }
};

std::unique_ptr<Process> start_agent(const std::string& config, const std::string& names, const Server& server,
                                     std::vector<std::string> flags = {}) {
  std::vector<std::string> argv = {agent_bin, config, "--agent", names, "--server", server.address()};
  argv.insert(argv.end(), flags.begin(), flags.end());
  return std::make_unique<Process>(argv);
}

std::vector<std::unique_ptr<Process>> start_agents(const std::string& config, const std::vector<std::string>& names,
                                                   const Server& server) {
  std::vector<std::unique_ptr<Process>> out;
  for (const std::string& n : names) out.push_back(start_agent(config, n, server));
  return out;
}

// A raw TCP client, for speaking (or not speaking) the protocol by hand.
struct RawClient {
  int fd = -1;
  explicit RawClient(const std::string& port) {
    fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(std::stoi(port)));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) ADD_FAILURE() << "cannot connect";
  }
  ~RawClient() { close(fd); }
  void send_bytes(std::span<const std::uint8_t> bytes) const { (void)::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL); }
  // Everything the server sends until it closes the connection (or 5 s pass).
  std::string read_until_closed() const {
    timeval tv{5, 0};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    std::string out;
    char buffer[4096];
    for (ssize_t n; (n = recv(fd, buffer, sizeof buffer, 0)) > 0;) out.append(buffer, static_cast<std::size_t>(n));
    return out;
  }
};

int count_rows(const std::string& csv) { return static_cast<int>(std::count(csv.begin(), csv.end(), '\n')) - 1; }

// The server opens the record file when every agent process has connected and the run
// starts: wait for it, and a little more.
void wait_until_running(const std::string& record) {
  for (int k = 0; k < 1000; ++k) {
    if (std::filesystem::exists(record)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
}

}  // namespace

TEST(AgentProcesses, RecordIsByteIdenticalForThreadsProcessesAndAMix) {
  const std::string config = ten_robots("equivalence.yaml");
  const std::string threads = temp_path("eq-threads.csv"), processes = temp_path("eq-processes.csv"), mixed = temp_path("eq-mixed.csv");
  ASSERT_EQ(run({server_bin, config, "--duration", "3", "--quiet", "--record", threads}).exit_code, 0);
  {
    Server server(config, {"--duration", "3", "--record", processes, "--process-agents", "all"});
    auto agents = start_agents(config, robot_names(10), server);
    const ProcessResult r = server.process->wait();
    EXPECT_EQ(r.exit_code, 0) << r.err;
    for (auto& a : agents) EXPECT_EQ(a->wait().exit_code, 0);
  }
  {
    Server server(config, {"--duration", "3", "--record", mixed, "--process-agents", "r_1,r_4,r_8", "--threads", "2"});
    auto one = start_agent(config, "r_1", server);
    auto two = start_agent(config, "r_4,r_8", server);  // one process hosting two agents
    const ProcessResult r = server.process->wait();
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(one->wait().exit_code, 0);
    EXPECT_EQ(two->wait().exit_code, 0);
  }
  const std::string reference = read_file(threads);
  EXPECT_EQ(count_rows(reference), 301 * 10);
  EXPECT_EQ(first_difference(reference, read_file(processes)), "");
  EXPECT_EQ(first_difference(reference, read_file(mixed)), "");
}

TEST(AgentProcesses, TheServersSeedReachesTheAgents) {
  const std::string config = ten_robots("seeded.yaml");
  const std::string threads = temp_path("seed-threads.csv"), processes = temp_path("seed-processes.csv");
  ASSERT_EQ(run({server_bin, config, "--duration", "1", "--quiet", "--seed", "99", "--record", threads}).exit_code, 0);
  Server server(config, {"--duration", "1", "--seed", "99", "--record", processes, "--process-agents", "r_0,r_5"});
  auto agent = start_agent(config, "r_0,r_5", server);
  ASSERT_EQ(server.process->wait().exit_code, 0);
  EXPECT_EQ(agent->wait().exit_code, 0);
  EXPECT_EQ(first_difference(read_file(threads), read_file(processes)), "");
}

TEST(AgentProcesses, AKilledAgentStopsTheRunUnderStop) {
  const std::string config = ten_robots("kill-stop.yaml");
  const std::string record = temp_path("kill-stop.csv"), stats = temp_path("kill-stop.json");
  Server server(config, {"--duration", "1e6", "--rtf", "50", "--record", record, "--stats", stats, "--process-agents", "all"});
  auto agents = start_agents(config, robot_names(10), server);
  wait_until_running(record);
  agents[3]->send(SIGKILL);
  const ProcessResult r = server.process->wait(std::chrono::seconds(20));
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("ascari-server: error: agent 'r_3' (process) was lost at step "), std::string::npos) << r.err;
  for (std::size_t k = 0; k < agents.size(); ++k) {
    const ProcessResult a = agents[k]->wait(std::chrono::seconds(10));
    EXPECT_FALSE(a.timed_out);
    EXPECT_EQ(a.exit_code, k == 3 ? -1 : 1) << a.err;
    if (k != 3) {
      EXPECT_NE(a.err.find("the run ended with an error: agent 'r_3' (process) was lost"), std::string::npos) << a.err;
    }
  }
  const std::string csv = read_file(record);
  EXPECT_EQ(count_rows(csv) % 10, 0);
  EXPECT_GT(count_rows(csv), 10);
  EXPECT_NE(read_file(stats).find("was lost at step"), std::string::npos);
}

TEST(AgentProcesses, AKilledAgentIsFrozenUnderFreeze) {
  const std::string config = ten_robots("kill-freeze.yaml");
  const std::string record = temp_path("kill-freeze.csv");
  Server server(config, {"--duration", "6", "--rtf", "5", "--record", record, "--process-agents", "all", "--on-agent-failure",
                         "freeze"});
  auto agents = start_agents(config, robot_names(10), server);
  wait_until_running(record);
  agents[7]->send(SIGKILL);
  const ProcessResult r = server.process->wait(std::chrono::seconds(30));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("agent 'r_7' frozen from step"), std::string::npos) << r.err;
  // r_7's last rows are all the same state; the others kept moving.
  std::vector<std::string> r7;
  std::istringstream lines(read_file(record));
  for (std::string line; std::getline(lines, line);)
    if (line.find(",r_7,") != std::string::npos) r7.push_back(line.substr(line.find(',')));
  ASSERT_EQ(r7.size(), 601u);
  EXPECT_EQ(r7[400], r7[600]);
  EXPECT_NE(r7[0], r7[600]);
}

TEST(AgentProcesses, AHungAgentMissesTheStepTimeout) {
  const std::string config = ten_robots("hung.yaml");
  const std::string record = temp_path("hung.csv");
  Server server(config, {"--duration", "1e6", "--rtf", "50", "--record", record, "--process-agents", "r_0,r_1", "--step-timeout", "0.5"});
  auto a = start_agent(config, "r_0", server);
  auto b = start_agent(config, "r_1", server);
  wait_until_running(record);
  b->send(SIGSTOP);
  const ProcessResult r = server.process->wait(std::chrono::seconds(20));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no reply within the step timeout of 500 ms"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("agent 'r_1' (process) was lost at step"), std::string::npos) << r.err;
  b->send(SIGCONT);
  EXPECT_EQ(a->wait().exit_code, 1);  // the run failed: the healthy agent is told so
  EXPECT_FALSE(b->wait(std::chrono::seconds(10)).timed_out);
}

TEST(AgentProcesses, AgentsExitWhenTheServerIsKilled) {
  const std::string config = ten_robots("server-killed.yaml");
  const std::string record = temp_path("server-killed.csv");
  Server server(config, {"--duration", "1e6", "--rtf", "20", "--record", record, "--process-agents", "r_0,r_1"});
  auto a = start_agent(config, "r_0", server);
  auto b = start_agent(config, "r_1", server);
  wait_until_running(record);
  server.process->send(SIGKILL);
  for (auto* agent : {a.get(), b.get()}) {
    const ProcessResult r = agent->wait(std::chrono::seconds(10));
    EXPECT_FALSE(r.timed_out);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("the server closed the connection"), std::string::npos) << r.err;
  }
}

TEST(AgentProcesses, MissingAgentsAreListedAfterTheConnectTimeout) {
  const std::string config = ten_robots("missing.yaml");
  Server server(config, {"--process-agents", "r_2,r_3,r_9", "--connect-timeout", "1"});
  auto a = start_agent(config, "r_3", server);
  const ProcessResult r = server.process->wait(std::chrono::seconds(10));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("agent processes did not connect within 1 s: r_2, r_9"), std::string::npos) << r.err;
  const ProcessResult agent = a->wait(std::chrono::seconds(10));
  EXPECT_EQ(agent.exit_code, 1);
  EXPECT_NE(agent.err.find("the run ended with an error: agent processes did not connect"), std::string::npos) << agent.err;
}

TEST(AgentProcesses, ADuplicateOrUnexpectedAgentIsRefusedOnBothSides) {
  const std::string config = ten_robots("duplicate.yaml");
  Server server(config, {"--process-agents", "r_0,r_1", "--connect-timeout", "5", "--duration", "0.5"});
  auto first = start_agent(config, "r_0", server);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const ProcessResult second = start_agent(config, "r_0", server)->wait(std::chrono::seconds(10));
  EXPECT_EQ(second.exit_code, 1);
  EXPECT_NE(second.err.find("the server refused this agent process: agent 'r_0' is already connected"), std::string::npos)
      << second.err;
  const ProcessResult thread_agent = start_agent(config, "r_5", server)->wait(std::chrono::seconds(10));
  EXPECT_NE(thread_agent.err.find("agent 'r_5' runs as a thread of the server"), std::string::npos) << thread_agent.err;
  auto last = start_agent(config, "r_1", server);
  const ProcessResult r = server.process->wait(std::chrono::seconds(20));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("refused agent process r_0"), std::string::npos) << r.err;
  EXPECT_EQ(first->wait().exit_code, 0);
  EXPECT_EQ(last->wait().exit_code, 0);
  // An agent the config does not have is caught before connecting.
  const ProcessResult unknown = run({agent_bin, config, "--agent", "r_77", "--server", server.address()});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("no agent 'r_77' in this config"), std::string::npos) << unknown.err;
}

TEST(AgentProcesses, TheTokenIsChecked) {
  const std::string config = ten_robots("token.yaml");
  Server server(config, {"--process-agents", "r_0", "--token", "s3cret", "--duration", "0.2"});
  const ProcessResult wrong = start_agent(config, "r_0", server, {"--token", "guess"})->wait(std::chrono::seconds(10));
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_NE(wrong.err.find("wrong or missing token"), std::string::npos) << wrong.err;
  auto right = start_agent(config, "r_0", server, {"--token", "s3cret"});
  EXPECT_EQ(server.process->wait().exit_code, 0);
  EXPECT_EQ(right->wait().exit_code, 0);
}

TEST(AgentProcesses, StrangersOnThePortAreDisconnectedAndTheRunGoesOn) {
  const std::string config = ten_robots("strangers.yaml");
  const std::string record = temp_path("strangers.csv"), reference = temp_path("strangers-ref.csv");
  ASSERT_EQ(run({server_bin, config, "--duration", "4", "--quiet", "--record", reference}).exit_code, 0);
  Server server(config, {"--duration", "4", "--rtf", "4", "--record", record, "--process-agents", "r_0"});
  auto agent = start_agent(config, "r_0", server);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  {
    RawClient http(server.port);
    const std::string get = "GET / HTTP/1.1\r\nHost: localhost\r\n\r\n";
    http.send_bytes(std::span(reinterpret_cast<const std::uint8_t*>(get.data()), get.size()));
    EXPECT_EQ(http.read_until_closed(), "");
  }
  wire::FrameEncoder encoder;
  {
    RawClient oversized(server.port);
    std::vector<std::uint8_t> frame(wire::header_size);
    wire::encode_header({wire::protocol_version, wire::FrameType::hello, 0, 0, 1u << 30},
                        std::span<std::uint8_t, wire::header_size>(frame.data(), wire::header_size));
    oversized.send_bytes(frame);
    EXPECT_EQ(oversized.read_until_closed(), "");
  }
  {
    RawClient old_version(server.port);
    auto frame = encoder.encode(wire::FrameType::hello, 0, 0, wire::Hello{});
    std::vector<std::uint8_t> bytes(frame.begin(), frame.end());
    bytes[4] = 9;
    old_version.send_bytes(bytes);
    EXPECT_EQ(old_version.read_until_closed(), "");
  }
  {
    RawClient garbage_payload(server.port);
    auto frame = encoder.encode(wire::FrameType::hello, 0, 0, wire::Hello{});
    std::vector<std::uint8_t> bytes(frame.begin(), frame.end());
    for (std::size_t k = wire::header_size; k < bytes.size(); ++k) bytes[k] = 0xff;
    garbage_payload.send_bytes(bytes);
    EXPECT_EQ(garbage_payload.read_until_closed(), "");
  }
  {
    RawClient wrong_abi(server.port);
    wire::Hello hello{"agent", 999, {"r_1"}, "x", ""};
    wrong_abi.send_bytes(encoder.encode(wire::FrameType::hello, 0, 0, hello));
    const std::string reply = wrong_abi.read_until_closed();
    EXPECT_NE(reply.find("plugin ABI 999, the server has " + std::to_string(ASCARI_PLUGIN_ABI_VERSION)), std::string::npos);
  }
  {
    RawClient steps_first(server.port);  // a stepping frame before any hello
    steps_first.send_bytes(encoder.encode(wire::FrameType::step_commands, 0, 5, wire::StepCommands{}));
    EXPECT_EQ(steps_first.read_until_closed(), "");
  }
  const ProcessResult r = server.process->wait(std::chrono::seconds(30));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::string other_version = "protocol error: protocol version 9, this side speaks version " + std::to_string(wire::protocol_version);
  for (const std::string& reason : {std::string("protocol error: not the ASCARI protocol (bad magic bytes)"),
                                    std::string("protocol error: frame of 1073741824 bytes is over the limit of 16777216"), other_version,
                                    std::string("protocol error: payload does not decode"), std::string("plugin ABI 999"),
                                    std::string("protocol error: expected hello, got step_commands")})
    EXPECT_NE(r.err.find(reason), std::string::npos) << reason << "\n" << r.err;
  EXPECT_EQ(agent->wait().exit_code, 0);
  EXPECT_EQ(read_file(record), read_file(reference)) << "the strangers changed nothing";
}

TEST(AgentProcesses, LaunchRunsEverythingAndPrefixesOutput) {
  const std::string config = ten_robots("launch.yaml");
  const ProcessResult r = run({launch_bin, config, "--duration", "1", "--process-agents", "r_0,r_1,r_2"}, std::chrono::seconds(60));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("[server] ascari-server: connected agent process r_1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[r_2] ascari-agent r_2: the run is over: finished"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[server] 10 agents, 100 steps"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[launch] server exited with status 0"), std::string::npos) << r.out;
}

TEST(AgentProcesses, LaunchStopsEverythingOnCtrlCAndLeavesNoOrphans) {
  const std::string config = ten_robots("launch-sigint.yaml");
  Process launch({launch_bin, config, "--duration", "1e6", "--rtf", "10", "--process-agents", "all"});
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  launch.send(SIGINT);
  const ProcessResult r = launch.wait(std::chrono::seconds(20));
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("interrupted"), std::string::npos) << r.out;
  const ProcessResult left = run({"/usr/bin/pgrep", "-f", config});
  EXPECT_EQ(left.out, "") << "processes left behind";
}

TEST(AgentProcesses, ALateAgentIsRefusedAndProcessComesFromTheConfig) {
  const std::string config = temp_path("late.yaml");
  {
    std::ifstream base(ten_robots("late-base.yaml"));
    std::ostringstream text;
    text << base.rdbuf();
    std::string yaml = text.str();
    yaml.replace(yaml.find("    COUNT: 10\n"), 14, "    COUNT: 10\n    PROCESS: process\n");
    yaml.replace(yaml.find("  - agent: r\n"), 13, "  - agent: solo\n    BEHAVIOR: unicycle\n    INITIAL: {x: 0, y: 0, theta: 0}\n  - agent: r\n");
    std::ofstream(config) << yaml;
  }
  const std::string record = temp_path("late.csv");
  Server server(config, {"--duration", "1e6", "--rtf", "10", "--record", record, "--process-agents", "r_0"});
  auto agent = start_agent(config, "r_0", server);
  wait_until_running(record);
  const ProcessResult late = start_agent(config, "solo", server)->wait(std::chrono::seconds(10));
  EXPECT_EQ(late.exit_code, 1);
  EXPECT_NE(late.err.find("the simulation has already started"), std::string::npos) << late.err;
  server.process->send(SIGINT);
  EXPECT_EQ(server.process->wait().exit_code, 0);
  EXPECT_EQ(agent->wait().exit_code, 0);

  // Without --process-agents, the config's PROCESS decides: every r_* is awaited, solo is not.
  Server from_config(config, {"--connect-timeout", "1"});
  const ProcessResult r = from_config.process->wait(std::chrono::seconds(10));
  EXPECT_NE(r.err.find("did not connect within 1 s: r_0, r_1, r_2, r_3, r_4, r_5, r_6, r_7, r_8, r_9\n"), std::string::npos) << r.err;
}

// What the control laws report (ascari/metrics.hpp) reaches --stats from agent processes as
// from threads of the server, and the ground truth is the server's own either way.
TEST(AgentProcesses, MetricsReachTheStatsWhereverTheLawsRun) {
  const std::string config = temp_path("metrics.yaml");
  std::ofstream(config) << R"(
WORLD:
  TIME_STEP: 0.01
  SEED: 4
  COLLISION_DISTANCE: 0.5
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: b
    COUNT: 4
    BEHAVIOR: unicycle
    CONTROLLER: beacon
    INITIAL: {x: 'i', y: 0, theta: 0}
    v: 0.1
    offset: 'i*0.01'
)";
  const std::string threads = temp_path("metrics-threads.json"), processes = temp_path("metrics-processes.json");
  ASSERT_EQ(run({server_bin, config, "--duration", "1", "--quiet", "--stats", threads}).exit_code, 0);
  const ProcessResult r = run({launch_bin, config, "--duration", "1", "--quiet", "--stats", processes, "--process-agents", "all"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json in_server = nlohmann::json::parse(read_file(threads)), in_processes = nlohmann::json::parse(read_file(processes));
  const nlohmann::json& m = in_server["metrics"];
  EXPECT_EQ(m["beacons_sent"]["sum"], 40) << m.dump();  // 4 agents, 10 broadcasts each
  EXPECT_EQ(m["beacons_heard"]["agents"], 4);
  EXPECT_NEAR(m["min_distance"].get<double>(), 1, 1e-9);
  EXPECT_EQ(m["collisions"], 0);
  EXPECT_EQ(in_server["agent_metrics"].size(), 4u);
  EXPECT_EQ(in_server["metrics"], in_processes["metrics"]);
  EXPECT_EQ(in_server["agent_metrics"], in_processes["agent_metrics"]);
}

// ascari-server as a user runs it: exit codes, files it writes, determinism, SIGINT.
#include "process.hpp"

#include <ascari/plugin.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <csignal>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

using namespace ascari::test;

namespace {
const std::string server = ASCARI_BIN_DIR "/ascari-server";
const std::string demo = ASCARI_TEST_DATA_DIR "/../configs/demo.yaml";
const std::string paper = ASCARI_TEST_DATA_DIR "/../configs/paper-example.yaml";

std::string write_config(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(ServerCli, VersionAndHelp) {
  const ProcessResult v = run({server, "--version"});
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.out.find("ascari-server 0.1.0 (plugin ABI " + std::to_string(ASCARI_PLUGIN_ABI_VERSION) + ")"), std::string::npos) << v.out;
  const ProcessResult h = run({server, "--help"});
  EXPECT_EQ(h.exit_code, 0);
  for (const char* flag : {"--duration", "--rtf", "--seed", "--record", "--stats", "--threads", "--quiet", "--check", "--list-plugins"})
    EXPECT_NE(h.out.find(flag), std::string::npos) << flag;
}

TEST(ServerCli, UsageErrorsExitWithTwo) {
  EXPECT_EQ(run({server}).exit_code, 2);
  EXPECT_EQ(run({server, paper, "--bogus"}).exit_code, 2);
  const ProcessResult r = run({server, paper, "--rtf", "fast"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("expected a positive number or 'max', got 'fast'"), std::string::npos) << r.err;
  EXPECT_EQ(run({server, paper, "--duration", "-1"}).exit_code, 2);
}

TEST(ServerCli, CheckValidatesAndRunsNothing) {
  const ProcessResult r = run({server, paper, "--check"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("OK (1 agents, 1 behaviours"), std::string::npos) << r.out;
  const ProcessResult missing = run({server, "/nonexistent/world.yaml", "--check"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err, "/nonexistent/world.yaml: cannot open the config file\n");
}

TEST(ServerCli, ListPluginsShowsParameters) {
  const ProcessResult r = run({server, "--list-plugins"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("go_to_goal 1.0 (control law)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("k_v"), std::string::npos);
  EXPECT_NE(r.out.find("unicycle 1.0 (dynamics)"), std::string::npos);
}

TEST(ServerCli, RunsThePaperExampleAndWritesStats) {
  const std::string stats = temp_path("paper-stats.json");
  const ProcessResult r = run({server, paper, "--duration", "2", "--stats", stats});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 agents, 2000 steps, 2.000 s simulated"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(read_file(stats));
  EXPECT_EQ(j["agents"], 1);
  EXPECT_EQ(j["steps"], 2000);
  EXPECT_DOUBLE_EQ(j["sim_time"].get<double>(), 2.0);
  EXPECT_GT(j["wall_time"].get<double>(), 0.0);
  EXPECT_GT(j["rtf"].get<double>(), 0.0);
}

TEST(ServerCli, RecordIsByteIdenticalAcrossRunsAndThreadCounts) {
  const std::string a = temp_path("demo-a.csv"), b = temp_path("demo-b.csv"), c = temp_path("demo-c.csv");
  ASSERT_EQ(run({server, demo, "--duration", "5", "--quiet", "--record", a, "--threads", "1"}).exit_code, 0);
  ASSERT_EQ(run({server, demo, "--duration", "5", "--quiet", "--record", b, "--threads", "1"}).exit_code, 0);
  ASSERT_EQ(run({server, demo, "--duration", "5", "--quiet", "--record", c, "--threads", "2"}).exit_code, 0);
  const std::string first = read_file(a);
  EXPECT_EQ(first.substr(0, first.find('\n')), "t,agent,x,y,theta");
  EXPECT_EQ(std::count(first.begin(), first.end(), '\n'), 1 + 51 * 30);  // t = 0, 0.1, ..., 5
  EXPECT_EQ(first, read_file(b));
  EXPECT_EQ(first, read_file(c));
}

TEST(ServerCli, SeedChangesRandomInitialStates) {
  const std::string a = temp_path("seed-a.csv"), b = temp_path("seed-b.csv");
  ASSERT_EQ(run({server, demo, "--duration", "0.1", "--quiet", "--record", a}).exit_code, 0);
  ASSERT_EQ(run({server, demo, "--duration", "0.1", "--quiet", "--record", b, "--seed", "7"}).exit_code, 0);
  EXPECT_NE(read_file(a), read_file(b));
}

TEST(ServerCli, BadConfigExitsWithTwoAndOneMessage) {
  const std::string bad = write_config("bad-behaviour.yaml", R"(WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x]
    DYNAMIC_MAP: {x: '1'}
  AGENTS:
  - agent: a
    BEHAVIOR: unicycel
    INITIAL: {x: 0}
)");
  const ProcessResult r = run({server, bad});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, bad + ":8:15: agent 'a': unknown behaviour 'unicycel' (defined: unicycle); did you mean 'unicycle'?\n");
}

TEST(ServerCli, FailingControlLawExitsWithOneAndKeepsTheRecord) {
  const std::string config = write_config("failing.yaml", R"(WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: bad
    BEHAVIOR: unicycle
    CONTROLLER: )" + std::string(ASCARI_TEST_PLUGIN_DIR) + R"(/throwing_law.so
    INITIAL: {x: 0, y: 0, theta: 0}
    fail_at_step: 100
)");
  const std::string record = temp_path("failing.csv"), stats = temp_path("failing.json");
  const ProcessResult r = run({server, config, "--duration", "10", "--record", record, "--stats", stats});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("ascari-server: error: agent 'bad', step 100: control law failed in control: sensor exploded"),
            std::string::npos)
      << r.err;
  const std::string csv = read_file(record);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 101);
  EXPECT_EQ(csv.substr(csv.rfind('\n', csv.size() - 2) + 1, 5), "0.1,b");
  EXPECT_EQ(nlohmann::json::parse(read_file(stats))["steps"], 100);
}

TEST(ServerCli, SigintStopsCleanlyWithEverythingFlushed) {
  const std::string record = temp_path("sigint.csv"), stats = temp_path("sigint.json");
  Process p({server, demo, "--duration", "1e9", "--rtf", "20", "--record", record, "--stats", stats});
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  p.send(SIGINT);
  const ProcessResult r = p.wait(std::chrono::seconds(10));
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(stats));
  EXPECT_TRUE(j["interrupted"].get<bool>());
  const std::string csv = read_file(record);
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv.back(), '\n');
  const long rows = std::count(csv.begin(), csv.end(), '\n') - 1;
  EXPECT_GT(rows, 30);
  EXPECT_EQ(rows % 30, 0) << "every recorded time has all 30 agents";
}

// --trace, stopped by SIGINT halfway: every message in it has its sent line before its
// deliveries and drops, the counts are the --stats ones, and ascari-trace sums it up (calling
// the named stage by its name).
TEST(ServerCli, TraceIsCompleteAfterSigintAndAscariTraceSumsItUp) {
  const std::string config = write_config("trace.yaml", R"(
WORLD:
  TIME_STEP: 0.01
  BEHAVIORS:
  - name: bot
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - {agent: b, COUNT: 8, BEHAVIOR: bot, CONTROLLER: beacon, INITIAL: {x: 'i', y: 0, theta: 0}, COMMUNICATION_AREA: circle(3)}
  COMMUNICATION:
  - plugin: range
  - plugin: drop
    name: loss
    probability: 0.2
)");
  const std::string trace = temp_path("trace.csv"), stats = temp_path("trace.json");
  Process p({server, config, "--rtf", "5", "--trace", trace, "--stats", stats, "--quiet"});
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  p.send(SIGINT);
  const ProcessResult r = p.wait(std::chrono::seconds(10));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(stats));
  std::istringstream lines(read_file(trace));
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "time,step,event,message,topic,type,sender,receiver,bytes,delay,stage,reason,distance,rssi");
  std::set<std::string> sent;
  std::uint64_t delivered = 0, dropped = 0;
  while (std::getline(lines, line)) {
    std::vector<std::string> f;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) f.push_back(cell);
    ASSERT_GE(f.size(), 9u) << line;
    if (f[2] == "sent") {
      sent.insert(f[3]);
    } else {
      EXPECT_TRUE(sent.count(f[3])) << "message " << f[3] << " " << f[2] << " before it was sent";
      (f[2] == "delivered" ? delivered : dropped) += 1;
    }
  }
  EXPECT_EQ(sent.size(), j["messages_sent"].get<std::uint64_t>());
  EXPECT_EQ(delivered, j["messages_delivered"].get<std::uint64_t>());
  EXPECT_EQ(dropped, j["messages_dropped"].get<std::uint64_t>());
  EXPECT_GT(dropped, 0u);
  EXPECT_EQ(j["channel_stages"][1]["plugin"], "drop");
  EXPECT_EQ(j["channel_stages"][1]["name"], "loss") << "a stage's name, when it has one";
  EXPECT_FALSE(j["channel_stages"][0].contains("name"));

  const ProcessResult summary = run({ASCARI_BIN_DIR "/ascari-trace", trace, "--links", "2"});
  ASSERT_EQ(summary.exit_code, 0) << summary.err;
  EXPECT_NE(summary.out.find(std::to_string(sent.size()) + " messages sent"), std::string::npos) << summary.out;
  EXPECT_NE(summary.out.find("1:loss"), std::string::npos) << summary.out;
  EXPECT_NE(summary.out.find("random loss " + std::to_string(dropped)), std::string::npos) << summary.out;
  const ProcessResult bad = run({ASCARI_BIN_DIR "/ascari-trace", config});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("not an ASCARI trace"), std::string::npos) << bad.err;
}

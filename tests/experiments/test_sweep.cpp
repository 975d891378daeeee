// ascari-sweep end to end: a real sweep of ascari-server runs over a drop probability and
// seeds, in parallel; its CSV, its resume, a failing run recorded as such, and the plot.
#include "process.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace ascari::test;
namespace fs = std::filesystem;

namespace {

const std::string sweep_bin = std::string(ASCARI_BIN_DIR) + "/ascari-sweep";

std::string beacons_config() {
  const std::string path = temp_path("sweep.yaml");
  std::ofstream(path) << R"(
WORLD:
  TIME_STEP: 0.01
  DURATION: 1
  BEHAVIORS:
  - name: bot
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - {agent: b, COUNT: 10, BEHAVIOR: bot, CONTROLLER: beacon, INITIAL: {x: 'i', y: 0, theta: 0}}
  COMMUNICATION:
  - plugin: ideal
  - plugin: drop
    probability: 0.1
)";
  return path;
}

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream lines(read_file(path));
  std::string line;
  while (std::getline(lines, line)) {
    std::vector<std::string>& row = rows.emplace_back();
    std::string cell;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        row.push_back(cell);
        cell.clear();
      } else {
        cell += c;
      }
    }
    row.push_back(cell);
  }
  return rows;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  EXPECT_NE(it, header.end()) << name;
  return static_cast<std::size_t>(it - header.begin());
}

}  // namespace

TEST(Sweep, CrossProductOfValuesAndSeedsInOneCsvWithAPlot) {
  const std::string config = beacons_config(), out = temp_path("sweep-out");
  const ProcessResult r = run({sweep_bin, config, "--set", "COMMUNICATION.1.probability=0,0.5,2", "--seeds", "2", "--jobs", "2", "--out", out,
                               "--plot", "messages_dropped:COMMUNICATION.1.probability"},
                              std::chrono::seconds(60));
  EXPECT_EQ(r.exit_code, 1) << "one value makes failing runs: " << r.err;
  EXPECT_NE(r.err.find("6 runs (6 run now, 0 done before, 2 failed)"), std::string::npos) << r.err;
  const auto rows = read_csv(out + "/results.csv");
  ASSERT_EQ(rows.size(), 7u);
  const auto& h = rows[0];
  const std::size_t p = column(h, "COMMUNICATION.1.probability"), seed = column(h, "seed"), status = column(h, "status"),
                    error = column(h, "error"), dropped = column(h, "messages_dropped"), sent = column(h, "messages_sent");
  for (std::size_t k = 1; k <= 6; ++k) {
    EXPECT_EQ(rows[k][seed], std::to_string(1 + (k - 1) % 2));
    if (rows[k][p] == "2") {
      EXPECT_EQ(rows[k][status], "failed");
      EXPECT_NE(rows[k][error].find("probability must be between 0 and 1, got 2"), std::string::npos) << rows[k][error];
      continue;
    }
    EXPECT_EQ(rows[k][status], "ok") << rows[k][error];
    EXPECT_GT(std::stod(rows[k][sent]), 0);
    if (rows[k][p] == "0") {
      EXPECT_EQ(rows[k][dropped], "0");
    } else {
      EXPECT_GT(std::stod(rows[k][dropped]), 0.3 * std::stod(rows[k][sent]) * 9) << "half of 9 receivers per broadcast";
    }
  }
  EXPECT_NE(rows[3][dropped], rows[4][dropped]) << "two seeds, two realisations";
  const std::string png = read_file(out + "/plot-messages_dropped-vs-COMMUNICATION.1.probability.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_NE(read_file(out + "/plot-messages_dropped-vs-COMMUNICATION.1.probability.svg").find("<svg"), std::string::npos);

  // Again in the same folder: the runs done are not run again; the failed ones are.
  const ProcessResult again = run({sweep_bin, config, "--set", "COMMUNICATION.1.probability=0,0.5,2", "--seeds", "2", "--out", out},
                                  std::chrono::seconds(60));
  EXPECT_NE(again.err.find("6 runs (2 run now, 4 done before, 2 failed)"), std::string::npos) << again.err;
  EXPECT_EQ(read_csv(out + "/results.csv"), rows);
}

TEST(Sweep, AKeyThatIsNotInTheConfigStopsItBeforeAnyRun) {
  const ProcessResult r = run({sweep_bin, beacons_config(), "--set", "COMMUNICATION.3.probability=0", "--out", temp_path("bad")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--set COMMUNICATION.3.probability: WORLD.COMMUNICATION is a list of 2 items, '3' is not one of its indices"),
            std::string::npos)
      << r.err;
  const ProcessResult k = run({sweep_bin, beacons_config(), "--set", "BEHAVIOURS.0.name=x", "--out", temp_path("bad2")});
  EXPECT_NE(k.err.find("WORLD has no key 'BEHAVIOURS' (it has: TIME_STEP, DURATION, BEHAVIORS, AGENTS, COMMUNICATION)"), std::string::npos)
      << k.err;
}

// For a cluster: the runs as shell commands, run elsewhere (here: by sh, one line each, as a
// Slurm array task or GNU parallel would), then collected; the metrics columns come along.
TEST(Sweep, EmittedCommandsRunAnywhereAndAreCollected) {
  const std::string config = beacons_config(), out = temp_path("sweep-cluster"), commands = temp_path("commands.txt");
  const std::vector<std::string> sweep = {sweep_bin, config, "--set", "COMMUNICATION.1.probability=0,0.5", "--seeds", "2", "--out", out};
  std::vector<std::string> emit = sweep;
  emit.insert(emit.end(), {"--emit-commands", commands});
  const ProcessResult emitted = run(emit);
  ASSERT_EQ(emitted.exit_code, 0) << emitted.err;
  EXPECT_NE(emitted.err.find("4 of 4 runs to do (0 done before)"), std::string::npos) << emitted.err;
  std::vector<std::string> lines;
  {
    std::istringstream in(read_file(commands));
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_FALSE(fs::exists(out + "/results.csv")) << "nothing ran";

  // Three of the four done "on the cluster"; collecting now shows the fourth as not run.
  for (std::size_t k = 0; k < 3; ++k) ASSERT_EQ(run({"/bin/sh", "-c", lines[k]}).exit_code, 0) << lines[k];
  std::vector<std::string> collect = sweep;
  collect.push_back("--collect");
  const ProcessResult partial = run(collect);
  EXPECT_EQ(partial.exit_code, 1) << partial.err;
  auto rows = read_csv(out + "/results.csv");
  ASSERT_EQ(rows.size(), 5u);
  const std::size_t status = column(rows[0], "status"), error = column(rows[0], "error"), heard = column(rows[0], "metrics.beacons_heard.sum");
  EXPECT_EQ(rows[3][status], "ok");
  EXPECT_FALSE(rows[3][heard].empty());
  EXPECT_EQ(rows[4][status], "failed");
  EXPECT_EQ(rows[4][error], "not run");

  // The fourth too; then the sweep run again has nothing left to run.
  ASSERT_EQ(run({"/bin/sh", "-c", lines[3]}).exit_code, 0);
  const ProcessResult again = run(sweep);
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("4 runs (0 run now, 4 done before, 0 failed)"), std::string::npos) << again.err;
  rows = read_csv(out + "/results.csv");
  for (std::size_t k = 1; k < rows.size(); ++k) EXPECT_EQ(rows[k][status], "ok");
  // No loss at p = 0: by the end each of the 10 has heard the 10 broadcasts of the 9 others.
  EXPECT_EQ(std::stod(rows[1][heard]), 900);
}

// One line per value of a second swept key: the paper's figures (a metric against the drop
// rate, one line per range).
TEST(Sweep, APlotWithOneLinePerValueOfAnotherKey) {
  const std::string config = beacons_config(), out = temp_path("sweep-by");
  const ProcessResult r = run({sweep_bin, config, "--set", "COMMUNICATION.1.probability=0,0.5", "--set", "AGENTS.0.COUNT=2,4", "--seeds", "2",
                               "--out", out, "--plot", "messages_delivered:COMMUNICATION.1.probability:AGENTS.0.COUNT"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string data = read_file(out + "/plot-messages_delivered-vs-COMMUNICATION.1.probability-by-AGENTS.0.COUNT.dat");
  // Two blocks (2 agents, 4 agents), each with both probabilities; at p = 0 two agents each hear the other 10 times.
  EXPECT_NE(data.find("# AGENTS.0.COUNT = 2\n0 \"0\" 20 0 2\n1 \"0.5\" "), std::string::npos) << data;
  EXPECT_NE(data.find("# AGENTS.0.COUNT = 4\n0 \"0\" "), std::string::npos) << data;
  EXPECT_TRUE(fs::exists(out + "/plot-messages_delivered-vs-COMMUNICATION.1.probability-by-AGENTS.0.COUNT.png"));
  const ProcessResult bad = run({sweep_bin, config, "--set", "COMMUNICATION.1.probability=0", "--out", out, "--plot", "messages_delivered:COMMUNICATION.1.probability:N"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("'N' is not a swept key"), std::string::npos) << bad.err;
}

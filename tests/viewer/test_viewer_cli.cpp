// ascari-viewer as a user runs it, with no display: a screenshot of a live run after N steps,
// a screenshot of a replayed record at a time, drawings published by a control law, and the
// errors of its command line.
#include "live_server.hpp"
#include "scene_painter.hpp"

#include <QImage>

#include <gtest/gtest.h>

#include <filesystem>

using namespace ascari;
using namespace ascari::test;

namespace {
const std::string viewer_exe = ASCARI_BIN_DIR "/ascari-viewer";

// Two agents that stand still at (5, 0) and (-5, 5) in BOUNDS of 20 m x 20 m, and a patrol robot
// that draws its route; fitted into 400 x 400 px the bounds make 400 / (20 * 1.16) px per metre.
std::string still_world(const std::string& name) {
  return write_config(name + ".yaml", R"(
WORLD:
  TIME_STEP: 0.01
  DURATION: 2
  RECORD_PERIOD: 0.1
  BOUNDS: [-10, -10, 10, 10]
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  - name: walker
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: east
    BEHAVIOR: unicycle
    INITIAL: {x: 5, y: 0, theta: 0}
  - agent: north
    BEHAVIOR: unicycle
    INITIAL: {x: -5, y: 5, theta: 0}
  - agent: guard
    BEHAVIOR: walker
    CONTROLLER: patrol
    INITIAL: {x: -8, y: -8, theta: 0}
    route: [[-8, -8], [8, -8]]
    v: 2
    colour: [0, 160, 0]
)");
}

QPoint pixel_of(double x, double y) {
  const double scale = 400 / (20 * 1.16);
  return {static_cast<int>(200 + x * scale) + 2, static_cast<int>(200 - y * scale)};
}

bool near(QColor got, QColor want) {
  return std::abs(got.red() - want.red()) < 30 && std::abs(got.green() - want.green()) < 30 && std::abs(got.blue() - want.blue()) < 30;
}
}  // namespace

// The same with the patrol law in an agent process or in the server: its drawings reach the
// viewer either way.
class ViewerLive : public testing::TestWithParam<bool> {};

TEST_P(ViewerLive, ScreenshotOfALiveRunAfterNSteps) {
  const bool in_process = GetParam();
  const std::string config = still_world(in_process ? "live-shot-process" : "live-shot");
  // Paused until the viewer is attached: the run takes half a second, and a busy machine may
  // take longer than that to start a viewer.
  LiveServer server = in_process ? LiveServer(config, {"--rtf", "4", "--quiet", "--paused", "--process-agents", "guard"}, "ascari-launch")
                                 : LiveServer(config, {"--rtf", "4", "--quiet", "--paused"});
  const std::string png = temp_path(in_process ? "live-process.png" : "live.png");
  std::filesystem::remove(png);
  Process viewer({viewer_exe, "--server", "127.0.0.1:" + std::to_string(server.port()), "--screenshot", png, "--at-step", "50", "--size",
                  "400x400", "--hide", "hud,names"});
  const std::string watched =
      server.status_until([](const std::string& s) { return status_field(s, "observers") == 1; }, std::chrono::seconds(20));
  ASSERT_EQ(status_field(watched, "observers"), 1u) << watched;
  EXPECT_EQ(server.control("resume").rfind("ok ", 0), 0u);
  const ProcessResult r = viewer.wait();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(server.wait().exit_code, 0);
  const QImage image(QString::fromStdString(png));
  ASSERT_EQ(image.size(), QSize(400, 400));
  EXPECT_TRUE(near(image.pixelColor(pixel_of(5, 0)), viewer::colors::behavior(0)));
  EXPECT_TRUE(near(image.pixelColor(pixel_of(-5, 5)), viewer::colors::behavior(0)));
  EXPECT_TRUE(near(image.pixelColor(pixel_of(0, 5)), viewer::colors::background));
  // The patrol law's drawings: its route's far waypoint, in its colour.
  EXPECT_TRUE(near(image.pixelColor(pixel_of(8, -8)), QColor(0, 160, 0)));
}

INSTANTIATE_TEST_SUITE_P(LawInTheServerOrInAnAgentProcess, ViewerLive, testing::Bool(),
                         [](const testing::TestParamInfo<bool>& p) { return p.param ? "AgentProcess" : "Server"; });

TEST(ViewerCli, ScreenshotOfAReplayAtATime) {
  const std::string config = still_world("replayed");
  const std::string record = temp_path("replayed.csv");
  ASSERT_EQ(run({ASCARI_BIN_DIR "/ascari-server", config, "--record", record, "--quiet"}).exit_code, 0);
  const std::string png = temp_path("replay.png");
  std::filesystem::remove(png);
  const ProcessResult r = run({viewer_exe, "--replay", record, "--config", config, "--screenshot", png, "--at-time", "1.5", "--size",
                               "400x400", "--hide", "hud,names,trails", "--select", "guard"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const QImage image(QString::fromStdString(png));
  EXPECT_TRUE(near(image.pixelColor(pixel_of(5, 0)), viewer::colors::behavior(0)));
  // The guard drives at 2 m/s along y = -8: at t = 1.5 s it is 3 m on, at x = -5.
  EXPECT_TRUE(near(image.pixelColor(pixel_of(-5, -8)), viewer::colors::behavior(1)));
  EXPECT_FALSE(near(image.pixelColor(pixel_of(-8, -8)), viewer::colors::behavior(1)));

  // Without the config, the record alone: agents still where the record says.
  const ProcessResult alone = run({viewer_exe, "--replay", record, "--screenshot", png, "--at-time", "0", "--size", "400x400"});
  EXPECT_EQ(alone.exit_code, 0) << alone.err;
}

TEST(ViewerCli, ErrorsSayWhatIsWrong) {
  EXPECT_EQ(run({viewer_exe, "--bogus"}).exit_code, 2);
  const ProcessResult both = run({viewer_exe, "--server", "a:1", "--replay", "x.csv"});
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("--server and --replay exclude each other"), std::string::npos) << both.err;
  const ProcessResult hide = run({viewer_exe, "--replay", "x.csv", "--hide", "clouds"});
  EXPECT_EQ(hide.exit_code, 2);
  EXPECT_NE(hide.err.find("--hide: no layer 'clouds' (layers: grid, bounds, obstacles, trails"), std::string::npos) << hide.err;
  const std::string bad = write_config("bad.csv", "t,agent,x,y\n0,a,1,2\n0,b,1\n");
  const ProcessResult record = run({viewer_exe, "--replay", bad, "--screenshot", temp_path("bad.png")});
  EXPECT_EQ(record.exit_code, 1);
  EXPECT_NE(record.err.find("bad.csv:3: 3 cells, the header has 4"), std::string::npos) << record.err;
  const ProcessResult nobody = run({viewer_exe, "--server", "127.0.0.1:1", "--screenshot", temp_path("none.png"), "--timeout", "0.5"});
  EXPECT_EQ(nobody.exit_code, 1);
  EXPECT_NE(nobody.err.find("no screenshot after 0.5 s: waiting for a server at 127.0.0.1:1"), std::string::npos) << nobody.err;
}

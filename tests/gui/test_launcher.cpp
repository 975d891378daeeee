// The launcher window driven as a user would: open a config, choose the agents, start the
// server with two control laws in agent processes, add a viewer, change the speed, pause,
// single-step, resume and stop; every process it started is then gone.
#include "launcher_window.hpp"
#include "live_server.hpp"

#include <QCoreApplication>

#include <gtest/gtest.h>

#include <signal.h>

#include <cerrno>

using namespace ascari;
using namespace ascari::test;
using Clock = std::chrono::steady_clock;

namespace {
bool process_until(const std::function<bool()>& done, std::chrono::milliseconds deadline = std::chrono::seconds(15)) {
  const auto until = Clock::now() + deadline;
  while (!done() && Clock::now() < until) QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
  return done();
}

bool alive(qint64 pid) { return kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH; }

int running_labelled(const gui::LauncherWindow& w, const QString& prefix) {
  int n = 0;
  for (const gui::ChildProcess* c : w.processes()) n += !c->done() && c->label().startsWith(prefix) ? 1 : 0;
  return n;
}
}  // namespace

TEST(Launcher, StartsPausesChangesSpeedAndStopsEverything) {
  const std::string config = write_config("gui.yaml", R"(
WORLD:
  TIME_STEP: 0.01
  DURATION: 1000
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: far
    BEHAVIOR: unicycle
    CONTROLLER: go_to_goal
    PROCESS: process
    INITIAL: {x: 0, y: 0, theta: 0}
    goal: [50, 0]
  - agent: r
    COUNT: 4
    BEHAVIOR: unicycle
    CONTROLLER: go_to_goal
    INITIAL: {x: 'i', y: 1, theta: 0}
    goal: [0, 50]
  - agent: left_out
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: -1, theta: 0}
)");
  gui::LauncherWindow window(ASCARI_BIN_DIR);
  ASSERT_TRUE(window.open(QString::fromStdString(config))) << window.summary().toStdString();
  window.set_count(1, 3);  // r_0 ... r_2
  window.set_count(2, 0);  // not left_out
  window.set_speed(1);
  window.start();
  ASSERT_TRUE(window.running()) << window.summary().toStdString();
  ASSERT_TRUE(process_until([&] { return window.last_status() && window.last_status()->step > 0; }))
      << window.summary().toStdString();
  EXPECT_EQ(running_labelled(window, "far"), 1);  // its control law in an ascari-agent process
  EXPECT_EQ(window.last_status()->speed, 1);

  window.add_viewer();
  EXPECT_TRUE(process_until([&] { return window.last_status()->observers == 1; })) << "the viewer did not attach";

  window.set_speed(10);
  EXPECT_TRUE(process_until([&] { return window.last_status()->speed == 10; }));
  window.pause();
  ASSERT_TRUE(process_until([&] { return window.last_status()->state == "paused"; }));
  const std::uint64_t paused_at = window.last_status()->step;
  process_until([] { return false; }, std::chrono::milliseconds(300));
  // The status says paused as soon as the pause is asked for; it takes effect between steps, so
  // the step in flight then (slow on a busy machine, with an agent process) may still end.
  const std::uint64_t held_at = window.last_status()->step;
  EXPECT_LE(held_at - paused_at, 1u) << "paused at step " << paused_at;
  window.step_once();
  EXPECT_TRUE(process_until([&] { return window.last_status()->step == held_at + 1; }));
  window.resume();
  EXPECT_TRUE(process_until([&] { return window.last_status()->step > held_at + 10 && window.last_status()->state == "running"; }));

  std::vector<qint64> pids;
  for (const gui::ChildProcess* c : window.processes()) pids.push_back(c->pid());
  ASSERT_EQ(pids.size(), 3u);  // server, far, viewer 1
  window.stop();
  ASSERT_TRUE(process_until([&] {
    for (const gui::ChildProcess* c : window.processes())
      if (!c->done()) return false;
    return true;
  }));
  for (qint64 pid : pids) EXPECT_FALSE(alive(pid)) << "process " << pid << " is still there";
  EXPECT_NE(window.summary().indexOf("4 agents"), -1) << window.summary().toStdString();
  EXPECT_NE(window.summary().indexOf("interrupted"), -1) << window.summary().toStdString();
  for (const gui::ChildProcess* c : window.processes()) {
    if (c->label() == "viewer 1") continue;  // stopped by SIGTERM
    EXPECT_EQ(c->exit_status(), 0) << c->label().toStdString() << ": " << c->state_text().toStdString();
  }
}

TEST(Launcher, AConfigThatDoesNotLoadIsShown) {
  gui::LauncherWindow window(ASCARI_BIN_DIR);
  const std::string bad = write_config("bad.yaml", "WORLD:\n  TIME_STEP: -1\n");
  EXPECT_FALSE(window.open(QString::fromStdString(bad)));
  EXPECT_NE(window.summary().indexOf("bad.yaml:"), -1) << window.summary().toStdString();
  window.start();
  EXPECT_FALSE(window.running());
}

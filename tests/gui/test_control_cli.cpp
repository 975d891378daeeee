// ascari-control, the control channel from a shell.
#include "live_server.hpp"

#include <gtest/gtest.h>

using namespace ascari::test;

TEST(ControlCli, OneCommandItsReplyAndStatus) {
  const std::string config = write_config("cli.yaml", R"(
WORLD:
  BEHAVIORS:
  - name: u
    states: [x]
    DYNAMIC_MAP: {x: '1'}
  AGENTS:
  - agent: a
    BEHAVIOR: u
    INITIAL: {x: 0}
)");
  LiveServer server(config, {"--paused", "--quiet"});
  const std::string control = ASCARI_BIN_DIR "/ascari-control";
  const std::string at = "127.0.0.1:" + std::to_string(server.port());
  const ProcessResult status = run({control, "--server", at, "status"});
  EXPECT_EQ(status.exit_code, 0);
  EXPECT_EQ(status.out, "ok step=0 time=0 state=paused speed=max rtf=0.000 observers=0\n");
  EXPECT_EQ(run({control, "--server", at, "step", "5"}).exit_code, 0);
  const ProcessResult bad = run({control, "--server", at, "speed", "fast"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(bad.err, "error speed: expected a positive number or 'max', got 'fast'\n");
  EXPECT_EQ(run({control, "--server", at}).exit_code, 2);
  EXPECT_EQ(run({control, "--server", at, "stop"}).exit_code, 0);
  EXPECT_EQ(server.wait().exit_code, 0);
  const ProcessResult gone = run({control, "--server", at, "status"});
  EXPECT_EQ(gone.exit_code, 1);
  EXPECT_NE(gone.err.find("Connection refused"), std::string::npos) << gone.err;
}

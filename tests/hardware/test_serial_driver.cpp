// The host driver's failures with no robot at all: a missing device, a file that is not a
// serial port, and a pty whose other end stays silent, talks garbage, or speaks another
// protocol version. Each must end in one clear error, within its timeout.
#include "serial_robot.hpp"
#include "test_frames.hpp"

#include <gtest/gtest.h>

#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <functional>
#include <random>
#include <thread>

using namespace ascari;
using namespace ascari::test;
using namespace std::chrono_literals;

namespace {

// A pty with only the test behind it; `talk`, when given, runs every 5 ms and its bytes go to
// the host.
class FakeRobot {
public:
  explicit FakeRobot(std::function<Bytes()> talk = {}) {
    termios raw{};
    cfmakeraw(&raw);
    cfsetspeed(&raw, B115200);
    char name[128];
    if (openpty(&master_, &slave_, name, &raw, nullptr) != 0) throw std::runtime_error("openpty failed");
    name_ = name;
    if (talk)
      thread_ = std::thread([this, talk] {
        while (!done_) {
          const Bytes b = talk();
          if (::write(master_, b.data(), b.size()) < 0) return;
          std::this_thread::sleep_for(5ms);
        }
      });
  }
  ~FakeRobot() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
    ::close(master_);
    ::close(slave_);
  }
  const std::string& name() const { return name_; }

private:
  int master_ = -1, slave_ = -1;
  std::string name_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

SerialRobotConfig config_for(const std::string& device) {
  SerialRobotConfig c;
  c.serial = device;
  c.connect_timeout = 300ms;
  return c;
}

struct Failure {
  std::string message;
  std::chrono::milliseconds took;
};

Failure open_failure(const SerialRobotConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  try {
    SerialRobot robot(config);
  } catch (const SerialRobotError& e) {
    EXPECT_EQ(e.device(), config.serial);
    return {e.what(), std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start)};
  }
  ADD_FAILURE() << "opening " << config.serial << " succeeded";
  return {};
}

}  // namespace

TEST(SerialDriver, AMissingDeviceIsNamed) {
  const Failure f = open_failure(config_for("/nonexistent/ttyASCARI"));
  EXPECT_EQ(f.message, "cannot open serial device /nonexistent/ttyASCARI: No such file or directory");
}

TEST(SerialDriver, AFileThatIsNotASerialPortIsRefused) {
  EXPECT_EQ(open_failure(config_for("/dev/null")).message,
            "cannot open serial device /dev/null: it is not a serial port (Inappropriate ioctl for device)");
}

TEST(SerialDriver, ABaudRateThePortCannotTakeIsRefused) {
  FakeRobot port;
  SerialRobotConfig config = config_for(port.name());
  config.baud = 12345;
  EXPECT_EQ(open_failure(config).message, "cannot set " + port.name() + " to 12345 baud, 8N1: Invalid argument");
}

TEST(SerialDriver, ASilentRobotTimesOutWithAHint) {
  FakeRobot silent;
  const Failure f = open_failure(config_for(silent.name()));
  EXPECT_EQ(f.message, "no valid frame from " + silent.name() +
                           " in 300 ms; check the baud rate and the cable (nothing received)");
  EXPECT_GE(f.took, 300ms);
  EXPECT_LT(f.took, 1500ms);
}

TEST(SerialDriver, AGarbageOnlyLineTimesOutWithWhatCame) {
  std::mt19937_64 random(99);
  FakeRobot noisy([&] {
    Bytes b(64);
    for (std::uint8_t& x : b) x = static_cast<std::uint8_t>(random());
    return b;
  });
  const Failure f = open_failure(config_for(noisy.name()));
  const std::string start = "no valid frame from " + noisy.name() + " in 300 ms; check the baud rate and the cable (";
  EXPECT_EQ(f.message.rfind(start, 0), 0) << f.message;
  EXPECT_NE(f.message.find(" bytes received, 0 valid frames, "), std::string::npos) << f.message;
  EXPECT_LT(f.took, 1500ms);
}

TEST(SerialDriver, AnotherProtocolVersionIsNamed) {
  FakeRobot future([] {
    Bytes raw = raw_frame(static_cast<std::uint8_t>(serial::FrameType::status), 0, Bytes(serial::Status::size, 0));
    raw[0] = 2;
    return wrapped(resealed(raw));
  });
  const Failure f = open_failure(config_for(future.name()));
  EXPECT_EQ(f.message, "the robot on " + future.name() +
                           " speaks serial protocol version 2, this host speaks 1; flash the firmware built from "
                           "this ASCARI (docs/hardware.md)");
}

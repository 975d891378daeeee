// The firmware's logic (firmware/ascari_robot/robot_logic.h) on the PC, with hand-computed
// expectations: integration within limits, duty and direction, the watchdog, odometry, and
// frames that must not actuate.
#include "robot_logic.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace ascari::serial;

namespace {

const Limits limits{0.15f, 0.5f, 0.4f, 4.0f, 1.0f, 8.0f};

// The robot as the sketch runs it: frames through the reader into the logic, and every 10 ms
// the watchdog, one control step and odometry from the commanded wheel speeds.
struct Robot {
  FrameReader reader{Receiver::robot};
  RobotLogic logic;
  std::uint32_t now = 1000;
  std::uint8_t seq = 0;

  template <class Payload>
  void send(const Payload& payload) {
    std::uint8_t bytes[max_encoded];
    const std::uint8_t n = encode(payload, seq++, bytes);
    for (std::uint8_t k = 0; k < n; ++k) {
      const ReadResult r = reader.push(bytes[k]);
      if (r == ReadResult::frame) logic.handle(reader.frame(), now);
      else if (r != ReadResult::none) logic.count(r);
    }
  }
  // A host that repeats `command` every 50 ms, as a control law would, for `ms`.
  void drive(const Command& command, std::uint32_t ms) {
    for (std::uint32_t t = 0; t < ms; t += 50) {
      send(command);
      run(50);
    }
  }
  void run(std::uint32_t ms) {
    for (std::uint32_t t = 0; t < ms; t += control_period_ms) {
      now += control_period_ms;
      logic.check_watchdog(now);
      logic.step(control_period_ms / 1000.0f);
      logic.integrate_odometry(logic.left_speed(), logic.right_speed(), control_period_ms / 1000.0f);
    }
  }
  Status status() const { return logic.status(now, 0); }
};

Robot enabled_robot() {
  Robot r;
  r.send(limits);
  r.send(Enable{});
  return r;
}

}  // namespace

TEST(SerialFirmwareLogic, NothingMovesBeforeConfigureAndEnable) {
  Robot r;
  r.send(Enable{});  // refused: no limits yet
  EXPECT_FALSE(r.logic.enabled());
  EXPECT_EQ(r.status().value_errors, 1);
  r.send(limits);
  r.send(Command{1, 0});  // valid, ignored while disabled
  r.run(100);
  EXPECT_EQ(r.logic.left_motor().duty, 0);
  EXPECT_EQ(r.status().flags, status_configured);
  r.send(Enable{});
  EXPECT_TRUE(r.logic.enabled());
  EXPECT_EQ(r.status().ack_seq, 3);
}

TEST(SerialFirmwareLogic, AccelerationsIntegrateIntoDutyAndDirection) {
  Robot r = enabled_robot();
  r.drive(Command{1, 0}, 100);  // 10 steps of 1 m/s^2 * 0.01 s: 0.1 m/s
  EXPECT_NEAR(r.logic.left_speed(), 0.1, 1e-6);
  EXPECT_NEAR(r.logic.right_speed(), 0.1, 1e-6);
  EXPECT_EQ(r.logic.left_motor().duty, 51);  // 0.1 / 0.5 * 255
  EXPECT_EQ(r.logic.left_motor().direction, 1);
  EXPECT_EQ(r.logic.right_motor().direction, 1);
  r.drive(Command{-1, 0}, 200);  // back through zero to -0.1 m/s
  EXPECT_NEAR(r.logic.left_speed(), -0.1, 1e-6);
  EXPECT_EQ(r.logic.left_motor().direction, -1);
  EXPECT_EQ(r.logic.right_motor().duty, 51);
}

TEST(SerialFirmwareLogic, CommandsAndSpeedsAreClippedToTheLimits) {
  Robot r = enabled_robot();
  r.drive(Command{5, 0}, 100);  // clipped to 1 m/s^2
  EXPECT_NEAR(r.logic.left_speed(), 0.1, 1e-6);
  EXPECT_TRUE(r.status().flags & status_saturated);
  r.drive(Command{5, 0}, 500);  // stops at max_linear_speed 0.4
  EXPECT_NEAR(r.logic.left_speed(), 0.4, 1e-6);
  EXPECT_EQ(r.logic.left_motor().duty, 204);  // 0.4 / 0.5 * 255
}

TEST(SerialFirmwareLogic, ATurnTheWheelsCannotFollowKeepsItsCurvature) {
  Robot r = enabled_robot();
  r.drive(Command{1, 8}, 1000);
  // Speeds grow as 1 : 8 until the outer wheel reaches 0.5 m/s: v + w * 0.075 = 0.5 with
  // w = 8 v gives v = 0.3125, w = 2.5; the wheels then hold 0.3125 -+ 0.1875.
  EXPECT_NEAR(r.logic.left_speed(), 0.125, 1e-5);
  EXPECT_NEAR(r.logic.right_speed(), 0.5, 1e-5);
  EXPECT_EQ(r.logic.left_motor().duty, 64);  // 0.125 / 0.5 * 255 = 63.75
  EXPECT_EQ(r.logic.right_motor().duty, 255);
  EXPECT_TRUE(r.status().flags & status_saturated);
}

TEST(SerialFirmwareLogic, TheWatchdogStopsTheMotors150msAfterTheLastValidFrame) {
  Robot r = enabled_robot();
  r.send(Command{1, 0});
  const std::uint32_t last = r.now;
  r.run(140);
  EXPECT_GT(r.logic.left_motor().duty, 0);
  EXPECT_FALSE(r.logic.check_watchdog(last + watchdog_ms - 1));
  EXPECT_TRUE(r.logic.check_watchdog(last + watchdog_ms));
  EXPECT_EQ(r.logic.left_motor().duty, 0);
  EXPECT_EQ(r.logic.right_motor().direction, 0);
  EXPECT_TRUE(r.status().flags & status_watchdog_stopped);
  r.run(500);
  EXPECT_EQ(r.status().watchdog_trips, 1);  // once per silence
  EXPECT_EQ(r.logic.left_motor().duty, 0);

  r.send(Command{1, 0});  // the next command resumes, from rest
  EXPECT_FALSE(r.status().flags & status_watchdog_stopped);
  r.run(50);
  EXPECT_NEAR(r.logic.left_speed(), 0.05, 1e-6);
}

TEST(SerialFirmwareLogic, StopHaltsAndDisables) {
  Robot r = enabled_robot();
  r.send(Command{1, 0});
  r.run(100);
  r.send(Stop{});
  EXPECT_EQ(r.logic.left_motor().duty, 0);
  EXPECT_FALSE(r.logic.enabled());
  r.send(Command{1, 0});
  r.run(100);
  EXPECT_EQ(r.logic.left_motor().duty, 0);
}

TEST(SerialFirmwareLogic, BadFramesAndBadValuesNeverActuate) {
  Robot r = enabled_robot();
  const float nan = std::nanf("");
  r.send(Command{nan, 0});
  r.send(Command{0, INFINITY});
  r.send(Limits{0.15f, 0.5f, -1, 4, 1, 8});
  std::uint8_t raw[max_frame], wire[max_encoded];
  std::uint8_t payload[Command::size];
  Command{1, 0}.write(payload);
  const auto push_raw = [&](std::uint8_t n) {
    const std::uint8_t m = wrap_frame(raw, n, wire);
    for (std::uint8_t k = 0; k < m; ++k)
      if (const ReadResult res = r.reader.push(wire[k]); res != ReadResult::none) {
        ASSERT_NE(res, ReadResult::frame);
        r.logic.count(res);
      }
  };
  std::uint8_t n = write_frame(0x01, 50, payload, Command::size, raw);
  raw[5] ^= 0x40;  // a bit flipped in the payload
  push_raw(n);
  push_raw(write_frame(0x01, 51, payload, Command::size - 1, raw));  // too short for a command
  push_raw(write_frame(0x7E, 52, payload, Command::size, raw));      // unknown type
  r.run(100);
  EXPECT_EQ(r.logic.left_motor().duty, 0);
  const Status s = r.status();
  EXPECT_EQ(s.value_errors, 3);
  EXPECT_EQ(s.crc_errors, 1);
  EXPECT_EQ(s.length_errors, 1);
  EXPECT_EQ(s.type_errors, 1);
  EXPECT_EQ(s.frames_ok, 2);  // limits and enable
}

TEST(SerialFirmwareLogic, OdometryFollowsStraightLinesAndArcs) {
  Robot r = enabled_robot();
  r.send(Pose{1, 2, 0});
  r.logic.integrate_odometry(0.2f, 0.2f, 1.0f);  // one second straight at 0.2 m/s
  Odometry o = r.logic.odometry(r.now);
  EXPECT_NEAR(o.x, 1.2, 1e-6);
  EXPECT_NEAR(o.y, 2.0, 1e-6);
  EXPECT_NEAR(o.v, 0.2, 1e-6);

  // Wheels at 0.1 and 0.2 m/s, 0.15 m apart: v = 0.15 m/s, w = 2/3 rad/s, an arc of radius
  // 0.225 m. After 1 s: theta = 2/3, x = R sin(theta), y = R (1 - cos(theta)).
  r.send(Pose{0, 0, 0});
  for (int k = 0; k < 100; ++k) r.logic.integrate_odometry(0.1f, 0.2f, 0.01f);
  o = r.logic.odometry(r.now);
  const double theta = 2.0 / 3, radius = 0.225;
  EXPECT_NEAR(o.theta, theta, 1e-5);
  EXPECT_NEAR(o.x, radius * std::sin(theta), 1e-5);
  EXPECT_NEAR(o.y, radius * (1 - std::cos(theta)), 1e-5);
  EXPECT_NEAR(o.w, theta, 1e-5);

  r.send(Pose{0, 0, 3.0f + 2 * 3.14159265f});  // headings are kept in (-pi, pi]
  EXPECT_NEAR(r.logic.odometry(r.now).theta, 3.0, 1e-5);
}

// The built firmware (.elf) on a simulated Uno (ascari-robot-sim), driven end to end by the
// real host driver over a pty: commands in, PWM duty and direction pins out; odometry back;
// the watchdog; broken frames; garbage; and the cable faults a host must survive. Motor
// timings are read in simulated time from the runner's report, so a loaded machine does not
// change them.
#include "robot_bench.hpp"
#include "serial_agent_io.hpp"
#include "serial_robot.hpp"
#include "test_frames.hpp"

#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <thread>

using namespace ascari;
using namespace ascari::test;
using namespace std::chrono_literals;

namespace {

// Calls `command` every 20 ms for `duration`: a control law's stream of commands.
void every_20ms(std::chrono::milliseconds duration, const std::function<void()>& command) {
  const auto end = std::chrono::steady_clock::now() + duration;
  while (std::chrono::steady_clock::now() < end) {
    command();
    std::this_thread::sleep_for(20ms);
  }
}

void drive(SerialRobot& robot, double v, double w, std::chrono::milliseconds duration) {
  every_20ms(duration, [&] { robot.command_velocities(v, w); });
}

// Drives until the motor report satisfies `reached` (at most 10 s): robust to a slow machine,
// where the simulated robot may lag the wall clock.
bool drive_until(const RobotBench& bench, SerialRobot& robot, double v, double w,
                 const std::function<bool(const MotorSample&)>& reached) {
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline) {
    robot.command_velocities(v, w);
    const std::vector<MotorSample> samples = bench.samples();
    if (!samples.empty() && reached(samples.back())) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

bool at_speed_limit(const MotorSample& s) { return s.left_pwm == 204 && s.right_pwm == 204; }  // 0.4 / 0.5 * 255

// Waits for a status frame that satisfies `ready` (at most 5 s: the robot may lag the wall
// clock on a slow machine).
RobotStatus wait_status(const SerialRobot& robot, const std::function<bool(const RobotStatus&)>& ready) {
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  RobotStatus s = robot.status();
  while (!ready(s) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
    s = robot.status();
  }
  return s;
}

template <class Call>
std::string error_of(Call&& call) {
  try {
    call();
  } catch (const SerialRobotError& e) {
    return e.what();
  }
  return "no error";
}

bool stopped(const MotorSample& s) { return s.left_pwm == 0 && s.right_pwm == 0; }
bool moving(const MotorSample& s) { return s.left_pwm > 0 && s.right_pwm > 0; }

// Simulated seconds from the last byte the robot received to the first report of both motors
// stopped after it.
double stop_delay(const std::vector<MotorSample>& samples) {
  std::size_t last = 0;
  for (std::size_t k = 1; k < samples.size(); ++k)
    if (samples[k].rx_bytes != samples[k - 1].rx_bytes) last = k;
  for (std::size_t k = last; k < samples.size(); ++k)
    if (stopped(samples[k])) return samples[k].t - samples[last].t;
  return INFINITY;
}

Bytes command_frame(float linear, float angular, std::uint8_t seq = 200) {
  Bytes payload(serial::Command::size);
  serial::Command{linear, angular}.write(payload.data());
  return raw_frame(static_cast<std::uint8_t>(serial::FrameType::command), seq, payload);
}

}  // namespace

TEST(SerialFirmwareInSimavr, CommandsSetPwmDutyAndDirectionPins) {
  RobotBench bench("pins");
  SerialRobot robot(bench.config());
  EXPECT_TRUE(stopped(bench.samples().back()));
  robot.enable();

  ASSERT_TRUE(drive_until(bench, robot, 1.0, 0, at_speed_limit));  // beyond 0.4 m/s: held at the limit
  drive(robot, 1.0, 0, 200ms);
  MotorSample s = bench.samples().back();
  EXPECT_TRUE(at_speed_limit(s));
  for (const MotorSample& m : bench.samples()) ASSERT_LE(m.left_pwm, 204) << "beyond the limit at t = " << m.t;
  EXPECT_EQ((std::vector{s.left_in1, s.left_in2, s.right_in3, s.right_in4}), (std::vector{1, 0, 1, 0}));
  EXPECT_NEAR(s.left_speed, 0.4, 1e-3);

  robot.stop();  // at once, not at the next control period: measured on the robot's clock
  ASSERT_TRUE(bench.wait_for([](const MotorSample& m) { return stopped(m); }, 5s));
  EXPECT_LT(stop_delay(bench.samples()), 0.02);
  s = bench.samples().back();
  EXPECT_EQ((std::vector{s.left_in1, s.left_in2, s.right_in3, s.right_in4}), (std::vector{0, 0, 0, 0}));

  robot.enable();
  // Spin clockwise at the 4 rad/s limit: wheels at +-0.3 m/s, 153 of 255.
  ASSERT_TRUE(drive_until(bench, robot, 0, -10, [](const MotorSample& m) { return m.left_pwm == 153; }));
  drive(robot, 0, -10, 200ms);
  s = bench.samples().back();
  EXPECT_EQ(s.left_pwm, 153);
  EXPECT_EQ(s.right_pwm, 153);
  EXPECT_EQ((std::vector{s.left_in1, s.left_in2, s.right_in3, s.right_in4}), (std::vector{1, 0, 0, 1}));
  EXPECT_NEAR(s.right_speed, -0.3, 1e-3);
}

TEST(SerialFirmwareInSimavr, OdometryComesBackAndAgreesWithTheMotors) {
  RobotBench bench("odometry");
  SerialRobot robot(bench.config());
  robot.set_pose(1, 2, 0);
  robot.enable();
  // As the agent process will run a law with commands [v, w] and states [x, y, theta].
  const SerialActuator actuator({"v", "w"});
  const SerialSensor sensor({"x", "y", "theta"});
  const std::vector<double> command{1.0, 0.0};
  ASSERT_TRUE(drive_until(bench, robot, 1.0, 0, at_speed_limit));
  // 0.2 s at the limit on the robot's clock, however far the simulated robot lags the wall's.
  const double at_limit = bench.samples().back().t;
  const auto give_up = std::chrono::steady_clock::now() + 5s;
  while (bench.samples().back().t < at_limit + 0.2 && std::chrono::steady_clock::now() < give_up) {
    actuator.send(robot, command);
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_GE(bench.samples().back().t, at_limit + 0.2) << "the robot's clock stood still";

  // Still commanding between the two frames: a host that fell silent would have the watchdog
  // stop the robot in 150 ms of its time.
  actuator.send(robot, command);
  const RobotOdometry a = robot.next_odometry();
  actuator.send(robot, command);
  const RobotOdometry b = robot.next_odometry();
  EXPECT_NEAR(b.v, 0.4, 1e-6);
  EXPECT_NEAR(b.left_speed, 0.4, 1e-6);
  EXPECT_NEAR(b.w, 0.0, 1e-6);
  EXPECT_NEAR((b.x - a.x) / ((b.robot_time_ms - a.robot_time_ms) / 1000.0), 0.4, 0.01);
  EXPECT_GT(b.received, a.received);
  std::vector<double> state(3);
  sensor.read(b, state);
  EXPECT_GT(state[0], 1.15);  // 0.08 m to reach 0.4 m/s, then at least 0.2 s at it, from x = 1
  EXPECT_NEAR(state[1], 2.0, 1e-6);
  EXPECT_NEAR(state[2], 0.0, 1e-6);

  // The runner's base, moved by the PWM it sees, started at 0 where the odometry said 1. Between
  // two report lines the duty is constant, so its x is linear in t.
  ASSERT_TRUE(bench.wait_for([&](const MotorSample& m) { return m.t >= b.robot_time_ms / 1000.0; }));
  const std::vector<MotorSample> samples = bench.samples();
  const auto after = std::find_if(samples.begin(), samples.end(),
                                  [&](const MotorSample& m) { return m.t >= b.robot_time_ms / 1000.0; });
  ASSERT_NE(after, samples.begin());
  const MotorSample& before = *(after - 1);
  const double x = before.x + (after->x - before.x) * (b.robot_time_ms / 1000.0 - before.t) / (after->t - before.t);
  EXPECT_NEAR(x + 1, b.x, 0.005);
  EXPECT_NEAR(after->y, 0.0, 0.001);  // the pins of one wheel may change a moment before the other's
}

TEST(SerialFirmwareInSimavr, TheWatchdogStopsTheMotorsWithin200ms) {
  RobotBench bench("watchdog");
  SerialRobot robot(bench.config());
  robot.enable();
  ASSERT_TRUE(drive_until(bench, robot, 1.0, 0, at_speed_limit));
  // The host falls silent until the motors stop; how soon is measured on the robot's clock.
  ASSERT_TRUE(bench.wait_for(stopped, 5s));

  const double delay = stop_delay(bench.samples());
  EXPECT_GE(delay, 0.140);  // the watchdog, not something earlier
  EXPECT_LE(delay, 0.200);
  const RobotStatus status = wait_status(robot, [](const RobotStatus& s) { return s.watchdog_stopped; });
  EXPECT_TRUE(status.watchdog_stopped);
  EXPECT_TRUE(status.enabled);
  EXPECT_EQ(status.watchdog_trips, 1);

  EXPECT_TRUE(drive_until(bench, robot, 1.0, 0, moving));  // the next command resumes
}

TEST(SerialFirmwareInSimavr, BrokenFramesNeverActuate) {
  RobotBench bench("broken");
  SerialRobot robot(bench.config());
  robot.enable();
  const Bytes good = command_frame(1.0f, 0.0f);
  Bytes bad_crc = good;
  bad_crc[6] ^= 0x10;
  Bytes lying_length = good;
  lying_length[3] = 7;
  Bytes unknown_type = good;
  unknown_type[1] = 0x7E;
  Bytes for_the_host = good;
  for_the_host[1] = static_cast<std::uint8_t>(serial::FrameType::odometry);
  Bytes other_version = good;
  other_version[0] = 2;
  const Bytes broken[] = {wrapped(bad_crc),
                          wrapped(resealed(lying_length)),
                          wrapped(raw_frame(0x01, 201, Bytes(serial::Command::size - 1, 0x40))),  // too short
                          wrapped(resealed(unknown_type)),
                          wrapped(resealed(for_the_host)),
                          wrapped(resealed(other_version))};
  for (const Bytes& frame : broken) {
    bench.inject(frame);
    std::this_thread::sleep_for(50ms);
  }
  const RobotStatus status = wait_status(robot, [](const RobotStatus& s) { return s.robot_errors.version_errors > 0; });
  EXPECT_EQ(status.robot_errors.crc_errors, 1);
  EXPECT_EQ(status.robot_errors.length_errors, 2);
  EXPECT_EQ(status.robot_errors.type_errors, 2);
  EXPECT_EQ(status.robot_errors.version_errors, 1);
  for (const MotorSample& s : bench.samples()) ASSERT_TRUE(stopped(s)) << "moved at t = " << s.t;

  bench.inject(wrapped(good));  // the same command, intact, does move it
  EXPECT_TRUE(bench.wait_for(moving, 5s));
}

TEST(SerialFirmwareInSimavr, GarbageIsSkippedWithoutAReset) {
  RobotBench bench("garbage");
  SerialRobot robot(bench.config());
  robot.enable();
  const RobotStatus before = robot.status();
  std::mt19937_64 random(5);
  Bytes garbage(600);
  for (std::uint8_t& b : garbage) b = static_cast<std::uint8_t>(random());
  bench.inject(garbage + wrapped(command_frame(1.0f, 0.0f)));
  EXPECT_TRUE(bench.wait_for(moving, 5s));

  const RobotStatus after = wait_status(robot, [&](const RobotStatus& s) { return s.received > before.received; });
  EXPECT_GT(after.robot_time_ms, before.robot_time_ms);  // the same run of the firmware: no reset
  EXPECT_GT(after.robot_errors.frames_ok, before.robot_errors.frames_ok);
  EXPECT_GT(after.robot_errors.crc_errors + after.robot_errors.length_errors + after.robot_errors.type_errors, 0);
  robot.stop();  // and the driver's own frames still get through
}

TEST(SerialFirmwareInSimavr, ClosingTheDriverStopsTheRobot) {
  RobotBench bench("close");
  {
    SerialRobot robot(bench.config());
    robot.enable();
    ASSERT_TRUE(drive_until(bench, robot, 1.0, 0, moving));
  }
  ASSERT_TRUE(bench.wait_for(stopped, 5s));
  EXPECT_LT(stop_delay(bench.samples()), 0.02);  // the stop frame, well before the watchdog (robot's clock)
}

TEST(SerialFirmwareInSimavr, APulledCableIsAnErrorNotAHang) {
  RobotBench bench("unplug");
  SerialRobot robot(bench.config());
  robot.enable();
  bench.signal(SIGKILL);
  const auto start = std::chrono::steady_clock::now();
  const std::string message = error_of([&] {
    while (true) robot.next_odometry();
  });
  EXPECT_EQ(message.rfind("reading " + bench.port() + " failed: ", 0), 0) << message;
  EXPECT_TRUE(message.ends_with("; was the robot unplugged?")) << message;
  EXPECT_EQ(error_of([&] { robot.command_accelerations(1, 0); }), message);
  // Told by the read that failed, not by the silence that follows: sooner than the driver
  // would call the robot silent.
  EXPECT_LT(std::chrono::steady_clock::now() - start, bench.config().frame_timeout);
}

TEST(SerialFirmwareInSimavr, ASilentRobotIsAnErrorUntilItTalksAgain) {
  RobotBench bench("silent");
  SerialRobotConfig config = bench.config();
  config.frame_timeout = 300ms;
  SerialRobot robot(config);
  bench.signal(SIGSTOP);
  std::this_thread::sleep_for(400ms);
  const std::string message = error_of([&] { robot.odometry(); });
  EXPECT_EQ(message.rfind("no valid frame from " + bench.port() + " in 300 ms; check the baud rate and the cable (", 0), 0)
      << message;
  bench.signal(SIGCONT);
  EXPECT_EQ(error_of([&] { robot.next_odometry(); }), "no error");
}

TEST(SerialFirmwareInSimavr, AWrongBaudRateIsAnErrorAndTheRobotRecovers) {
  RobotBench bench("baud");
  SerialRobotConfig config = bench.config();
  config.baud = 9600;  // the firmware runs at 115200
  config.connect_timeout = 500ms;
  const auto start = std::chrono::steady_clock::now();
  const std::string message = error_of([&] { SerialRobot robot(config); });
  EXPECT_LT(std::chrono::steady_clock::now() - start, 1500ms);
  EXPECT_EQ(message.rfind("no valid frame from " + bench.port() + " in 500 ms; check the baud rate and the cable (", 0), 0)
      << message;
  EXPECT_NE(message.find(" bytes received, 0 valid frames, "), std::string::npos) << message;

  config.baud = 115200;
  SerialRobot robot(config);  // the firmware shrugged the garbled bytes off
  const RobotStatus status = robot.status();
  EXPECT_GT(status.robot_errors.crc_errors + status.robot_errors.length_errors + status.robot_errors.type_errors, 0);
  EXPECT_FALSE(status.enabled);
}

// ASCARI robot firmware for an Arduino Uno driving a differential-drive base through an
// L298N-style motor driver. It takes the host's frames over the USB serial port (the protocol
// in ascari_serial_protocol.h, docs/serial-protocol.md), integrates the commanded
// accelerations into wheel speeds within the configured limits, drives the motors, and reports
// odometry and status at fixed rates. Everything that decides is in robot_logic.h; this file
// only moves bytes, time and pins.
#include <Arduino.h>

#include "ascari_serial_protocol.h"
#include "l298n_pins.h"
#include "robot_logic.h"

using namespace ascari::serial;

static FrameReader reader(Receiver::robot);
static RobotLogic robot;
static uint8_t sent_seq;
static uint32_t last_control_ms, last_odometry_ms, last_status_ms;

// No battery sensing is wired: the status reports 0 mV ("not measured"). With a divider from
// the battery to A0, return analogRead(A0) * 5000UL / 1023 * (divider ratio) here.
static uint16_t battery_millivolts() { return 0; }

template <class Payload>
static void send(const Payload& payload) {
  uint8_t bytes[max_encoded];
  Serial.write(bytes, encode(payload, sent_seq++, bytes));
}

static void send_status(uint32_t now) {
  send(robot.status(now, battery_millivolts()));
  last_status_ms = now;
}

static void drive(const MotorPins& pins, MotorOutput out) {
  analogWrite(pins.enable, out.duty);
  digitalWrite(pins.forward, out.direction > 0 ? HIGH : LOW);
  digitalWrite(pins.backward, out.direction < 0 ? HIGH : LOW);
}

static void drive_motors() {
  drive(left_motor_pins, robot.left_motor());
  drive(right_motor_pins, robot.right_motor());
}

static void setup_motor(const MotorPins& pins) {
  pinMode(pins.enable, OUTPUT);
  pinMode(pins.forward, OUTPUT);
  pinMode(pins.backward, OUTPUT);
}

void setup() {
  setup_motor(left_motor_pins);
  setup_motor(right_motor_pins);
  drive_motors();
  Serial.begin(default_baud);
  last_control_ms = last_odometry_ms = last_status_ms = millis();
}

void loop() {
  while (Serial.available() > 0) {
    const ReadResult result = reader.push(static_cast<uint8_t>(Serial.read()));
    if (result == ReadResult::none) continue;
    if (result != ReadResult::frame) {
      robot.count(result);
      continue;
    }
    const uint32_t now = millis();
    const bool answer = robot.handle(reader.frame(), now);
    drive_motors();  // enable and stop act at once, not at the next control period
    if (answer) send_status(now);
  }

  const uint32_t now = millis();
  if (robot.check_watchdog(now)) drive_motors();
  // Fixed periods, caught up if the loop was late: the integration stays exact.
  while (now - last_control_ms >= control_period_ms) {
    last_control_ms += control_period_ms;
    const float dt = control_period_ms / 1000.0f;
    robot.step(dt);
    // Encoders would give measured wheel speeds here; without them, the commanded ones.
    robot.integrate_odometry(robot.left_speed(), robot.right_speed(), dt);
    drive_motors();
  }
  if (now - last_odometry_ms >= odometry_period_ms) {
    last_odometry_ms = now;
    send(robot.odometry(now));
  }
  if (now - last_status_ms >= status_period_ms) send_status(now);
}

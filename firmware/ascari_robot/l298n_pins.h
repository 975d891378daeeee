// The Uno pins wired to an L298N-style motor driver (docs/hardware.md shows the wiring). The
// simulator runner (firmware/sim) reads the motors from these same pins, so the firmware and
// its test bench cannot disagree on them. PWM pins must be ones analogWrite() drives: 3, 5, 6,
// 9, 10 or 11.
#pragma once

#include <stdint.h>

namespace ascari {
namespace serial {

struct MotorPins {
  uint8_t enable;    // PWM: the bridge's ENA / ENB
  uint8_t forward;   // high to drive forward: IN1 / IN3
  uint8_t backward;  // high to drive backward: IN2 / IN4
};

const MotorPins left_motor_pins = {5, 4, 7};    // ENA, IN1, IN2 (motor A)
const MotorPins right_motor_pins = {6, 8, 12};  // ENB, IN3, IN4 (motor B)

}  // namespace serial
}  // namespace ascari

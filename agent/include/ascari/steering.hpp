// Steering a unicycle (x, y, theta; commands v, w) to a point: the speed proportional to the
// distance, the turn rate to the heading error, both saturated, turning on the spot first
// when the point is behind. Shared by control laws that drive toward a goal, a centroid, a
// waypoint.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ascari {

struct UnicycleCommand {
  double v = 0, w = 0;
};

struct Steering {
  double k_v = 0.5;    // 1/s: v = k_v * distance
  double k_w = 2.0;    // 1/s: w = k_w * heading error
  double v_max = 1.0;  // m/s
  double w_max = 2.0;  // rad/s
  double tolerance = 0.05;  // m: closer than this, stop

  UnicycleCommand toward(double x, double y, double theta, double goal_x, double goal_y) const {
    const double dx = goal_x - x, dy = goal_y - y;
    // sqrt rather than hypot, and a rounding wrap rather than remainder: this runs for every
    // agent at every control step, and those two libm calls were a third of its cost.
    const double distance = std::sqrt(dx * dx + dy * dy);
    if (distance < tolerance) return {};
    const double raw = std::atan2(dy, dx) - theta;
    const double error = raw - 2.0 * std::numbers::pi * std::nearbyint(raw / (2.0 * std::numbers::pi));
    const double alignment = std::max(0.0, std::cos(error));
    return {std::clamp(k_v * distance * alignment, -v_max, v_max), std::clamp(k_w * error, -w_max, w_max)};
  }
};

}  // namespace ascari

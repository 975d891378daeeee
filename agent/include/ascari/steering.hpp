// Steering a unicycle (x, y, theta; commands v, w) to a point: the speed proportional to the
// distance, the turn rate to the heading error, both saturated, turning on the spot first
// when the point is behind. Shared by control laws that drive toward a goal, a centroid, a
// waypoint.
#pragma once

#include <ascari/plugin.hpp>
#include <ascari/value.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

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

  // The gains and limits a control law's parameters give (k_v, k_w, v_max, w_max, tolerance),
  // these defaults for those it does not.
  static Steering from(const Parameters& p) {
    Steering s;
    s.k_v = p.get("k_v", s.k_v);
    s.k_w = p.get("k_w", s.k_w);
    s.v_max = p.get("v_max", s.v_max);
    s.w_max = p.get("w_max", s.w_max);
    s.tolerance = p.get("tolerance", s.tolerance);
    return s;
  }
  // A control law's own parameters, then these, for its describe(); `stop_help` says what the
  // tolerance is to.
  static std::vector<ParameterDescription> parameters(std::vector<ParameterDescription> own, const std::string& stop_help) {
    const Steering d;
    own.insert(own.end(), {{"k_v", Value::format_number(d.k_v), "speed gain (1/s): v = k_v * distance"},
            {"k_w", Value::format_number(d.k_w), "turn gain (1/s): w = k_w * heading error"},
            {"v_max", Value::format_number(d.v_max), "speed limit (m/s)"},
            {"w_max", Value::format_number(d.w_max), "turn-rate limit (rad/s)"},
            {"tolerance", Value::format_number(d.tolerance), stop_help}});
    return own;
  }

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

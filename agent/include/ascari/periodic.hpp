// Something a control law does every `period` seconds from `offset` on (a broadcast, an
// update), at the control steps that reach those times.
#pragma once

#include <cmath>

namespace ascari {

class Periodic {
public:
  explicit Periodic(double period = 1.0, double offset = 0.0) : period_(period), offset_(offset), next_(offset) {}

  // True at the first control step at or after the time due; the next time is then the first
  // after `t`, counted from the offset (no drift from summing), so a period shorter than the
  // control period is due at every control step.
  bool due(double t) {
    if (t + tolerance() < next_) return false;
    next_ = offset_ + (std::floor((t + tolerance() - offset_) / period_) + 1) * period_;
    return true;
  }
  void reset() { next_ = offset_; }
  // A time at or just before the first at which due() is true again: for
  // ControlStep::idle_until, which may wake a law early but never late.
  double next() const { return next_ - 2 * tolerance(); }

private:
  // Well below any time step, so that k * TIME_STEP meets n * period.
  double tolerance() const { return 1e-6 * period_; }
  double period_, offset_, next_;
};

}  // namespace ascari

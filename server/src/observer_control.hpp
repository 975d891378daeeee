// The control channel: pause, single steps, resume, speed changes and stop, asked for from any
// thread (a control connection on the observer port, see docs/protocol.md) and applied by the
// run between two steps. The commands are lines of text, so that a script can drive a run
// with `ascari-control` or any TCP client:
//
//   pause | resume | step [N] | speed X|max | stop | status | token T
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

namespace ascari {

class RunControl {
public:
  // speed: the real-time factor to pace at, 0 for as fast as possible.
  explicit RunControl(double speed = 0, bool paused = false);

  void pause();
  void resume();
  // Pauses, then lets `steps` more steps run (added to those not yet run).
  void step(std::uint64_t steps);
  void set_speed(double speed);
  // Ends the run as SIGINT does: cleanly, marked interrupted.
  void stop();

  double speed() const { return speed_.load(std::memory_order_relaxed); }
  // Paused with no step left to run, and no step in flight: a pause asked during a step is
  // reported once that step is over.
  bool paused() const;
  // Paused, perhaps with single steps left: the run must ask next_step() before stepping.
  bool holding() const { return holding_.load(std::memory_order_relaxed); }
  bool stop_requested() const { return stop_.load(std::memory_order_relaxed); }

  // For the run, before a step when holding(): true when a step may run now (a granted
  // single step); otherwise waits up to `wait` for a change and returns false.
  bool next_step(std::chrono::milliseconds wait);
  // For the run, around Engine::step().
  void set_stepping(bool stepping) { stepping_.store(stepping, std::memory_order_release); }
  // For the run, after each step (once its listener was told): uses up a granted step, so
  // that paused() is true only once the last one is over.
  void step_taken();

private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::atomic<bool> holding_;  // paused (the step path reads it without the lock)
  std::uint64_t granted_ = 0;
  std::atomic<double> speed_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> stepping_{false};
};

// One line of the control channel applied to `control`; the error to send back when it is
// not a command (nullopt: done). `token` is handled by the connection, not here.
std::optional<std::string> apply_control_command(RunControl& control, std::string_view line);

// The real-time factor as a command line and a status line write it: a number, or "max" for 0.
std::string speed_text(double speed);
// "max" or a positive number; nullopt for anything else.
std::optional<double> parse_speed(std::string_view text);

}  // namespace ascari

#include "observer_control.hpp"

#include <charconv>
#include <cmath>
#include <vector>

namespace ascari {

RunControl::RunControl(double speed, bool paused) : holding_(paused), speed_(speed) {}

void RunControl::pause() {
  std::lock_guard lock(mutex_);
  holding_ = true;
  granted_ = 0;
}

void RunControl::resume() {
  {
    std::lock_guard lock(mutex_);
    holding_ = false;
    granted_ = 0;
  }
  changed_.notify_all();
}

void RunControl::step(std::uint64_t steps) {
  {
    std::lock_guard lock(mutex_);
    holding_ = true;
    granted_ += steps;
  }
  changed_.notify_all();
}

void RunControl::set_speed(double speed) { speed_.store(speed, std::memory_order_relaxed); }

void RunControl::stop() {
  stop_.store(true);
  changed_.notify_all();
}

bool RunControl::paused() const {
  std::lock_guard lock(mutex_);
  return holding_ && granted_ == 0 && !stepping_.load(std::memory_order_acquire);
}

bool RunControl::next_step(std::chrono::milliseconds wait) {
  std::unique_lock lock(mutex_);
  if (holding_ && granted_ == 0)
    changed_.wait_for(lock, wait, [&] { return !holding_ || granted_ > 0 || stop_.load(); });
  return !holding_ || granted_ > 0;
}

void RunControl::step_taken() {
  if (!holding_.load(std::memory_order_relaxed)) return;
  std::lock_guard lock(mutex_);
  if (holding_ && granted_ > 0) --granted_;
}

std::string speed_text(double speed) {
  if (speed <= 0) return "max";
  char text[32];
  const auto r = std::to_chars(text, text + sizeof text, speed);
  return std::string(text, r.ptr);
}

std::optional<double> parse_speed(std::string_view text) {
  if (text == "max") return 0.0;
  double x = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), x);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !(x > 0) || !std::isfinite(x)) return std::nullopt;
  return x;
}

namespace {
std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t k = 0;
  while (k < line.size()) {
    while (k < line.size() && (line[k] == ' ' || line[k] == '\t' || line[k] == '\r')) ++k;
    const std::size_t start = k;
    while (k < line.size() && line[k] != ' ' && line[k] != '\t' && line[k] != '\r') ++k;
    if (k > start) out.push_back(line.substr(start, k - start));
  }
  return out;
}

const char* const usage = "commands: status, pause, resume, step [N], speed X|max, stop";
}  // namespace

std::optional<std::string> apply_control_command(RunControl& control, std::string_view line) {
  const std::vector<std::string_view> w = words(line);
  if (w.empty()) return std::string("empty command; ") + usage;
  const std::string_view verb = w[0];
  const std::size_t args = w.size() - 1;
  if ((verb == "status" || verb == "pause" || verb == "resume" || verb == "stop") && args == 0) {
    if (verb == "pause") control.pause();
    if (verb == "resume") control.resume();
    if (verb == "stop") control.stop();
    return std::nullopt;
  }
  if (verb == "step" && args <= 1) {
    std::uint64_t n = 1;
    if (args == 1) {
      const auto r = std::from_chars(w[1].data(), w[1].data() + w[1].size(), n);
      if (r.ec != std::errc() || r.ptr != w[1].data() + w[1].size() || n == 0)
        return "step: expected a whole number of steps > 0, got '" + std::string(w[1]) + "'";
    }
    control.step(n);
    return std::nullopt;
  }
  if (verb == "speed" && args == 1) {
    const std::optional<double> speed = parse_speed(w[1]);
    if (!speed) return "speed: expected a positive number or 'max', got '" + std::string(w[1]) + "'";
    control.set_speed(*speed);
    return std::nullopt;
  }
  return "cannot do '" + std::string(line.substr(0, 80)) + "'; " + usage;
}

}  // namespace ascari

// The tasks of a task-assignment world, and what one robot knows of them. The schedule (where
// each task is, when it appears, its deadline, its value over time) is the WORLD variable
// TASKS, which every robot and the `tasks` world plugin read; that a task is done is news,
// which reaches a robot later: from the robot that did it, through its broadcasts
// (merge_done), or from the simulator's `tasks` world plugin (set_done). Shared by the
// task_assignment control law and the tasks world plugin.
#pragma once

#include <ascari/value.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace task_assignment {

struct Task {
  std::string name;
  double x = 0, y = 0;
  double appear = 0;                                           // s
  double deadline = std::numeric_limits<double>::infinity();  // s
  double value = 0;                                            // at `appear`
  double value_rate = 0;                                       // per second after `appear`
  double duration = 0;                                         // s of service
  double radius = 0.5;                                         // m: where a robot serves it

  double value_at(double t) const { return value + value_rate * (t - appear); }
  // Where a robot at (px, py) serves it.
  bool contains(double px, double py) const { return std::hypot(px - x, py - y) < radius; }
};

// Below any time step: times that are sums of steps meet the durations they should.
constexpr double time_tolerance = 1e-9;

// A robot that has served a task since `since` has done it at t: the one rule of the law and
// of the tasks world plugin, so that both see a task done at the same control step.
inline bool served_long_enough(const Task& task, double since, double t) { return t - since + time_tolerance >= task.duration; }

// TASKS: a list of {name, at: [x, y], value, appear, deadline, value_rate, duration, radius};
// throws ascari::ParameterError at the place in the config of what is wrong.
std::vector<Task> parse_tasks(const ascari::Value& list);
// CHARGERS: a list of [x, y].
std::vector<std::array<double, 2>> parse_chargers(const ascari::Value& list);

class TaskBoard {
public:
  explicit TaskBoard(std::vector<Task> tasks) : tasks_(std::move(tasks)), done_(tasks_.size(), 0) {}

  std::size_t size() const { return tasks_.size(); }
  const Task& operator[](std::size_t k) const { return tasks_[k]; }

  // Appeared, before its deadline, and not known to be done: part of the problem at t.
  bool open(std::size_t k, double t) const { return !done_[k] && t >= tasks_[k].appear && t < tasks_[k].deadline; }
  bool done(std::size_t k) const { return done_[k] != 0; }
  void set_done(std::size_t k) { done_[k] = 1; }
  // One flag per task, as robots pass them on: what another board knows is merged with
  // merge_done, so that the news spreads even to robots that never heard the one who did it.
  const std::vector<std::uint8_t>& done_flags() const { return done_; }
  void merge_done(const std::vector<std::uint8_t>& flags);
  void forget() { done_.assign(tasks_.size(), 0); }

private:
  std::vector<Task> tasks_;
  std::vector<std::uint8_t> done_;
};

}  // namespace task_assignment

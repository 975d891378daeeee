// What goes over the network in a task-assignment world: the robots' bids on the law's topic
// ("task_assignment"), which the `tasks` world plugin hears too (for who claims what), and
// the board that plugin publishes on its topic ("tasks"), which the robots read with
// `world_tasks: true`. One definition for both ends: a topic's type is checked by its name.
#pragma once

#include <ascari/drawing.hpp>

#include <cereal/types/vector.hpp>

#include <cstdint>
#include <vector>

namespace task_assignment {

// What a robot is doing, as it last said: relayed by every robot that heard it, so that each
// one counts the choices of all, not only of those in its range.
struct Status {
  double at = -1;             // when the robot said it; -1: never heard of
  std::int32_t choice = -1;   // its best task at its prices (its local subgradient), -1 for none
  std::int32_t claim = -1;    // the task it is committed to, -1 for none
  double serving_since = -1;  // when it began to serve its claim; -1 while it does not
  template <class Archive>
  void serialize(Archive& a) {
    a(at, choice, claim, serving_since);
  }
};

// A robot's broadcast on the law's topic.
struct Bid {
  std::vector<double> prices;      // one per task of TASKS, 0 for those not open
  std::vector<Status> robots;      // one per agent of the world, the sender's own included
  std::vector<std::uint8_t> done;  // one per task of TASKS
  template <class Archive>
  void serialize(Archive& a) {
    a(prices, robots, done);
  }
};

// Where a task is in its life. In this order: a robot's own view of a task is the largest
// that applies.
enum class TaskPhase : std::uint8_t {
  waiting,  // before `appear`
  open,     // appeared, before its deadline, nobody at it nor committed to it
  taken,    // a robot is committed to it (it said so on the law's topic), none serves it yet
  serving,  // a robot is inside its circle while it is open: its service time runs
  done,     // served for its duration before the deadline
  expired,  // the deadline passed, undone
};

// One task on the board the world publishes.
struct TaskState {
  std::uint8_t phase = 0;  // a TaskPhase
  // serving: the robot in the circle, those committed to the task first, then the earliest
  // in, then the lowest id; done: the robot that did it; taken: the lowest-id robot committed
  // to it; -1 otherwise. An agent index, as Message::sender_id.
  std::int32_t by = -1;
  double since = -1;  // serving: since when; done: when done; expired: when it expired; else -1
  double value = 0;   // its value at `time` (done: at completion)
  TaskPhase task_phase() const { return static_cast<TaskPhase>(phase); }
  bool operator==(const TaskState&) const = default;
  template <class Archive>
  void serialize(Archive& a) {
    a(phase, by, since, value);
  }
};

// The board, from the simulator's true states: published by the `tasks` world plugin to every
// agent, past the channel, when it changes and at least every `period` seconds.
struct TaskStates {
  double time = 0;                   // of the states it was judged from
  std::vector<TaskState> tasks;      // one per entry of TASKS, in order
  std::vector<std::int32_t> claims;  // one per agent: the task it last said it is committed to, -1 for none
  template <class Archive>
  void serialize(Archive& a) {
    a(time, tasks, claims);
  }
};

// The colour of a task in that phase, the same in the law's drawing and the world's.
inline ascari::Color phase_color(TaskPhase p) {
  static constexpr ascari::Color colors[] = {{170, 170, 170}, {40, 110, 220}, {240, 150, 30},
                                             {240, 150, 30},  {60, 170, 80},  {200, 60, 60}};
  return colors[static_cast<int>(p)];
}
// Served and done tasks are drawn filled.
inline bool phase_filled(TaskPhase p) { return p == TaskPhase::serving || p == TaskPhase::done; }

}  // namespace task_assignment

#include "task_board.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace task_assignment {

namespace {

constexpr std::array<const char*, 8> task_keys{"name", "at", "appear", "deadline", "value", "value_rate", "duration", "radius"};

std::string known_keys() {
  std::string out;
  for (const char* k : task_keys) out += (out.empty() ? "" : ", ") + std::string(k);
  return out;
}

double number(const ascari::Value& entry, const char* key, double fallback) {
  const ascari::Value* v = entry.find(key);
  return v ? v->as_number() : fallback;
}

}  // namespace

std::vector<Task> parse_tasks(const ascari::Value& list) {
  std::vector<Task> tasks;
  for (const ascari::Value& entry : list.as_list()) {
    for (const ascari::Value::Entry& e : entry.as_map())
      if (std::find_if(task_keys.begin(), task_keys.end(), [&](const char* k) { return e.key == k; }) == task_keys.end())
        e.value.fail("TASKS: unknown key '" + e.key + "' (a task has: " + known_keys() + ")");
    Task t;
    t.name = entry.at("name").as_string();
    for (const Task& other : tasks)
      if (other.name == t.name) entry.at("name").fail("TASKS: a second task named '" + t.name + "'");
    const auto at = entry.at("at").as<std::array<double, 2>>();
    t.x = at[0];
    t.y = at[1];
    t.value = entry.at("value").as_number();
    t.appear = number(entry, "appear", t.appear);
    t.deadline = number(entry, "deadline", t.deadline);
    if (!(t.deadline > t.appear))
      entry.at("deadline").fail("TASKS: task '" + t.name + "': deadline " + ascari::Value::format_number(t.deadline) +
                                " is not after appear " + ascari::Value::format_number(t.appear));
    t.value_rate = number(entry, "value_rate", t.value_rate);
    t.duration = number(entry, "duration", t.duration);
    if (!(t.duration >= 0)) entry.at("duration").fail("TASKS: task '" + t.name + "': duration must be >= 0");
    t.radius = number(entry, "radius", t.radius);
    if (!(t.radius > 0)) entry.at("radius").fail("TASKS: task '" + t.name + "': radius must be > 0");
    tasks.push_back(std::move(t));
  }
  return tasks;
}

std::vector<std::array<double, 2>> parse_chargers(const ascari::Value& list) {
  std::vector<std::array<double, 2>> out;
  for (const ascari::Value& point : list.as_list()) out.push_back(point.as<std::array<double, 2>>());
  return out;
}

void TaskBoard::merge_done(const std::vector<std::uint8_t>& flags) {
  if (flags.size() != done_.size())
    throw std::runtime_error("a robot reports " + std::to_string(flags.size()) + " tasks, this one has " +
                             std::to_string(done_.size()) + ": every robot must have the same TASKS");
  for (std::size_t k = 0; k < flags.size(); ++k) done_[k] = done_[k] || flags[k];
}

}  // namespace task_assignment

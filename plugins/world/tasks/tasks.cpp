// tasks: the world plugin of task-assignment worlds, the paper's "the tasks' state is sent
// through the network by the simulator, so the various agents can know if a task is already
// taken, or expired". It owns the tasks of the WORLD variable TASKS (the format the
// task_assignment law reads, plugins/shared/tasks/task_board.hpp) and judges their state from
// the agents' true states, not from what the agents say:
//
//   waiting  before `appear`;
//   open     appeared, before its deadline, nobody at it nor committed to it;
//   taken    a robot is committed to it: it said so on the law's topic (`claims_topic`),
//            which the world hears whatever the channel did;
//   serving  a robot is inside its circle while it is open (robots committed to it first,
//            then the earliest in, then the lowest id);
//   done     a robot stayed inside the circle for `duration` seconds while it was open,
//            counted at the control steps as the law counts them (in the same order);
//   expired  its deadline came first.
//
// At every control step it publishes the board (TaskStates, task_messages.hpp) on `topic` to
// every agent, past the channel chain, when the board changed (a phase, who, since when, a
// claim) and at least every `period` seconds; the law reads it with `world_tasks: true`.
//
// Parameters (its entry in WORLD_PLUGINS):
//   topic           "tasks"            topic of the board
//   claims_topic    "task_assignment"  the law's topic, heard for the robots' claims ("": none)
//   period          1                  s: the longest time between two boards (0: every control step)
//   charger_radius  0.5                m: the radius the WORLD's CHARGERS are drawn with
//
//   WORLD_PLUGINS:
//   - plugin: tasks
//
// Metrics (metrics.tasks.NAME in --stats): done, expired, value_collected (each task's value
// at completion), mean_latency (done time - appear, over the tasks done), double_service (pairs
// of robots that each stayed in one task's circle for its duration at overlapping times: 0
// when the assignment is feasible), and the series open_tasks (once a second: the tasks
// open, taken or served). Drawings: tasks (a circle by phase, its name and value), service (a
// line from each serving robot to its task), chargers.
#include <tasks/task_board.hpp>
#include <tasks/task_messages.hpp>

#include <ascari/periodic.hpp>
#include <ascari/transceiver.hpp>
#include <ascari/world_plugin.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace task_assignment {
namespace {

const std::vector<std::string> parameter_names{"topic", "claims_topic", "period", "charger_radius"};

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

class Tasks : public ascari::WorldPlugin {
public:
  static ascari::PluginDescription describe() {
    return {"tasks", "1.0",
            "The tasks of WORLD TASKS as the simulator sees them: waiting, open, taken (from the robots' claims on the "
            "law's topic), served, done and expired, judged from the true states; published to every robot past the "
            "channel, drawn, and counted (done, expired, value_collected, mean_latency, double_service).",
            {{"topic", "tasks", "topic the board is published on, to every agent"},
             {"claims_topic", "task_assignment", "the task_assignment law's topic, heard for who is committed to what (\"\": none)"},
             {"period", "1", "seconds: the board is published when it changes and at least this often (0: at every control step)"},
             {"charger_radius", "0.5", "m: the radius the WORLD's CHARGERS are drawn with"}}};
  }

  void init(ascari::WorldSetup& world) override {
    world_ = &world;
    const ascari::Parameters& p = world.parameters();
    for (const std::string& key : p.keys())
      if (std::find(parameter_names.begin(), parameter_names.end(), key) == parameter_names.end())
        p.value().at(key).fail("tasks: unknown parameter '" + key + "' (it has: " + joined(parameter_names) + ")");
    const ascari::Value* tasks = world.world().find("TASKS");
    if (!tasks) throw ascari::ParameterError("the WORLD has no TASKS (a list of {name, at: [x, y], value, ...})");
    tasks_ = parse_tasks(*tasks);
    if (const ascari::Value* chargers = world.world().find("CHARGERS")) chargers_ = parse_chargers(*chargers);
    period_ = p.number_in("period", 1, 0, 1e12);
    publish_ = ascari::Periodic(period_ > 0 ? period_ : 1);
    const double charger_radius = p.number_in("charger_radius", 0.5, 1e-9, 1e12);
    const std::string topic = p.get<std::string>("topic", "tasks");
    if (topic.empty()) p.value().at("topic").fail("topic: expected a topic name, got an empty text");
    board_sender_ = std::make_unique<ascari::Sender<TaskStates>>(world, topic);
    const std::string claims = p.get<std::string>("claims_topic", "task_assignment");
    if (!claims.empty()) claims_ = std::make_unique<ascari::Receiver<Bid>>(world, claims);

    ascari::Drawing& layer = world.drawings().layer("chargers");
    layer.clear();
    for (const auto& c : chargers_) {
      layer.circle({c[0], c[1]}, charger_radius, ascari::Color{120, 200, 120, 160}, true);
      layer.text({c[0], c[1]}, "charger", ascari::Color{30, 100, 30});
    }
    reset();
  }

  void update(const ascari::AgentStates& states) override {
    const double t = states.time;
    if (claims_) hear_claims();
    watch(states, t);
    judge(t);
    // A value that runs down is not news: the robots work it out from TASKS.
    const bool changed = board_.claims != sent_.claims ||
                         !std::equal(board_.tasks.begin(), board_.tasks.end(), sent_.tasks.begin(), sent_.tasks.end(),
                                     [](const TaskState& a, const TaskState& b) { return a.phase == b.phase && a.by == b.by && a.since == b.since; });
    const bool due = publish_.due(t);
    if (changed || due || period_ == 0) {
      board_.time = t;
      board_sender_->send(board_);
      sent_ = board_;
    }
    if (report_.due(t)) {
      double open = 0;
      for (const TaskState& s : board_.tasks)
        if (const TaskPhase p = s.task_phase(); p == TaskPhase::open || p == TaskPhase::taken || p == TaskPhase::serving) open += 1;
      world_->metrics().sample("open_tasks", t, open);
    }
    draw(states);
  }

  void reset() override {
    const std::size_t n = world_->agents().size(), m = tasks_.size();
    board_.time = 0;
    board_.tasks.assign(m, TaskState{});
    board_.claims.assign(n, -1);
    sent_ = TaskStates{};
    inside_since_.assign(n * m, -1);
    full_.assign(n * m, 0);
    last_full_exit_.assign(n * m, -std::numeric_limits<double>::infinity());
    serving_since_.assign(n * m, -1);
    publish_.reset();
    report_.reset();
    done_ = expired_ = doubles_ = 0;
    value_ = latency_ = 0;
    drawn_.clear();
    served_.clear();
    ascari::Metrics& metrics = world_->metrics();
    metrics.clear();
    report_metrics();
    world_->drawings().layer("tasks").clear();
    world_->drawings().layer("service").clear();
  }

private:
  // The task each robot last said it is committed to, whatever the channel did with it.
  void hear_claims() {
    for (const ascari::Message<Bid>& message : claims_->receive()) {
      const Bid& bid = message.data;
      if (bid.prices.size() != tasks_.size() || bid.robots.size() != board_.claims.size())
        throw std::runtime_error("agent '" + message.sender + "' on topic '" + claims_->topic() + "' reports " +
                                 std::to_string(bid.prices.size()) + " tasks and " + std::to_string(bid.robots.size()) +
                                 " agents, the world has " + std::to_string(tasks_.size()) + " and " +
                                 std::to_string(board_.claims.size()));
      const std::uint32_t j = message.sender_id;
      if (j < board_.claims.size()) board_.claims[j] = bid.robots[j].claim;
    }
  }

  bool live(std::size_t k, double t) const {
    const TaskPhase p = board_.tasks[k].task_phase();
    return p != TaskPhase::done && p != TaskPhase::expired && t >= tasks_[k].appear && t < tasks_[k].deadline;
  }

  // Who is inside which circle: stays for double_service, whatever the task's phase, and
  // service times while the task is open.
  void watch(const ascari::AgentStates& states, double t) {
    const std::size_t m = tasks_.size();
    for (std::size_t i = 0; i < states.agents.size(); ++i) {
      const double x = states.agents[i].x, y = states.agents[i].y;
      const bool located = std::isfinite(x) && std::isfinite(y);
      for (std::size_t k = 0; k < m; ++k) {
        const std::size_t at = i * m + k;
        const bool inside = located && tasks_[k].contains(x, y);
        if (inside) {
          if (inside_since_[at] < 0) {
            inside_since_[at] = t;
            full_[at] = 0;
          }
          if (!full_[at] && served_long_enough(tasks_[k], inside_since_[at], t)) {
            full_[at] = 1;
            count_double_service(i, k);
          }
          if (serving_since_[at] < 0 && live(k, t)) serving_since_[at] = t;
        } else {
          if (inside_since_[at] >= 0 && full_[at]) last_full_exit_[at] = t;
          inside_since_[at] = -1;
          full_[at] = 0;
          serving_since_[at] = -1;
        }
      }
    }
  }

  // Robot i has just stayed in task k's circle for its duration: each other robot that has
  // too, at a time that overlaps, makes a pair (counted once, by the later of the two).
  void count_double_service(std::size_t i, std::size_t k) {
    const std::size_t m = tasks_.size();
    const double since = inside_since_[i * m + k];
    for (std::size_t j = 0; j < board_.claims.size(); ++j) {
      if (j == i) continue;
      const std::size_t at = j * m + k;
      if ((inside_since_[at] >= 0 && full_[at]) || last_full_exit_[at] > since) ++doubles_;
    }
    report_metrics();
  }

  void judge(double t) {
    const std::size_t n = board_.claims.size(), m = tasks_.size();
    for (std::size_t k = 0; k < m; ++k) {
      TaskState& s = board_.tasks[k];
      const Task& task = tasks_[k];
      const TaskPhase phase = s.task_phase();
      if (phase == TaskPhase::done || phase == TaskPhase::expired) continue;
      if (t < task.appear) {
        s = {static_cast<std::uint8_t>(TaskPhase::waiting), -1, -1, task.value};
        continue;
      }
      if (t >= task.deadline) {
        s = {static_cast<std::uint8_t>(TaskPhase::expired), -1, t, task.value_at(t)};
        ++expired_;
        report_metrics();
        continue;
      }
      // Of the robots in the circle, those committed to the task first, then the earliest in,
      // then the lowest id: the first of those that have served long enough does it, else the
      // first of all serves it.
      const auto since = [&](std::size_t i) { return serving_since_[i * m + k]; };
      const auto claims = [&](std::size_t i) { return board_.claims[i] == static_cast<std::int32_t>(k); };
      constexpr std::size_t nobody = std::numeric_limits<std::size_t>::max();
      std::size_t doer = nobody, server = nobody, claimant = nobody;
      for (std::size_t i = 0; i < n; ++i) {
        if (claims(i) && claimant == nobody) claimant = i;
        if (since(i) < 0) continue;
        const auto before = [&](std::size_t other) { return other == nobody || std::tuple(!claims(i), since(i)) < std::tuple(!claims(other), since(other)); };
        if (served_long_enough(task, since(i), t) && before(doer)) doer = i;
        if (before(server)) server = i;
      }
      const auto agent = [](std::size_t i) { return static_cast<std::int32_t>(i); };
      if (doer != nobody) {
        s = {static_cast<std::uint8_t>(TaskPhase::done), agent(doer), t, task.value_at(t)};
        ++done_;
        value_ += s.value;
        latency_ += t - task.appear;
        report_metrics();
      } else if (server != nobody) {
        s = {static_cast<std::uint8_t>(TaskPhase::serving), agent(server), since(server), task.value_at(t)};
      } else if (claimant != nobody) {
        s = {static_cast<std::uint8_t>(TaskPhase::taken), agent(claimant), -1, task.value_at(t)};
      } else {
        s = {static_cast<std::uint8_t>(TaskPhase::open), -1, -1, task.value_at(t)};
      }
    }
  }

  void report_metrics() {
    ascari::Metrics& metrics = world_->metrics();
    metrics.set("done", done_);
    metrics.set("expired", expired_);
    metrics.set("value_collected", value_);
    metrics.set("mean_latency", done_ > 0 ? latency_ / static_cast<double>(done_) : 0);
    metrics.set("double_service", doubles_);
  }

  // The tasks layer only when a phase, who or a shown value changes; the service lines when
  // who serves or where they stand does.
  void draw(const ascari::AgentStates& states) {
    looks_.clear();
    for (const TaskState& s : board_.tasks) looks_.push_back({s.phase, s.by, 0, std::round(s.value * 10) / 10});
    if (looks_ != drawn_) {
      drawn_ = looks_;
      ascari::Drawing& layer = world_->drawings().layer("tasks");
      layer.clear();
      for (std::size_t k = 0; k < tasks_.size(); ++k) {
        const Task& task = tasks_[k];
        const TaskPhase p = board_.tasks[k].task_phase();
        layer.circle({task.x, task.y}, task.radius, phase_color(p), phase_filled(p), 2);
        layer.text({task.x, task.y + task.radius}, task.name + " " + ascari::Value::format_number(looks_[k].value), phase_color(p));
      }
    }
    serving_.clear();
    for (std::size_t k = 0; k < tasks_.size(); ++k)
      if (const TaskState& s = board_.tasks[k]; s.task_phase() == TaskPhase::serving) {
        const ascari::AgentView& robot = states.agents[static_cast<std::size_t>(s.by)];
        serving_.push_back({robot.x, robot.y});
        serving_.push_back({tasks_[k].x, tasks_[k].y});
      }
    if (serving_ == served_) return;
    served_ = serving_;
    ascari::Drawing& layer = world_->drawings().layer("service");
    layer.clear();
    for (std::size_t l = 0; l + 1 < serving_.size(); l += 2) layer.line(serving_[l], serving_[l + 1], ascari::Color{240, 150, 30}, 3);
  }

  ascari::WorldSetup* world_ = nullptr;
  std::vector<Task> tasks_;
  std::vector<std::array<double, 2>> chargers_;
  double period_ = 1;
  std::unique_ptr<ascari::Sender<TaskStates>> board_sender_;
  std::unique_ptr<ascari::Receiver<Bid>> claims_;
  ascari::Periodic publish_, report_{1.0};

  TaskStates board_, sent_;  // as judged at this step; as last published
  // By robot i and task k, at i * tasks + k: since when it is inside the circle (-1: outside),
  // whether this stay has lasted the task's duration, when its last such stay ended, and
  // since when it has been inside while the task was open (-1: not).
  std::vector<double> inside_since_;
  std::vector<std::uint8_t> full_;
  std::vector<double> last_full_exit_;
  std::vector<double> serving_since_;
  double done_ = 0, expired_ = 0, doubles_ = 0, value_ = 0, latency_ = 0;

  std::vector<TaskState> looks_, drawn_;     // what the tasks layer shows
  std::vector<ascari::Point> serving_, served_;  // the service lines' ends
};

}  // namespace
}  // namespace task_assignment

ASCARI_PLUGIN(task_assignment::Tasks)

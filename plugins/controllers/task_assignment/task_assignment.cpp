// task_assignment: distributed task assignment by a dual subgradient method (the ASCARI
// paper, section 6). Robots r, each with its own speed and cost factor, share out the tasks k
// of the WORLD variable TASKS, each robot doing one task at a time and each task done by one
// robot at most, at the least total cost; robot r doing task k costs
//
//   c_rk = cost_r * T_rk - value_k(t + T_rk + duration_k),   T_rk = distance(r, k) / speed_r
//
// (the time it drives, against the value it would collect, finishing then); a task it cannot
// finish before its deadline is not for it. Each robot keeps its own copy of the task prices
// lambda (the multipliers of "each task at most once") and, every `period` seconds:
//
//   1. averages its prices with the last ones heard from each neighbour (consensus);
//   2. steps them along the total subgradient, from the last choice it knows of every robot
//      (the task it is committed to, for a robot not heard of for `memory` seconds):
//        lambda_k <- max(0, average_k + alpha_n * (robots choosing k - 1)),
//        alpha_n = step / sqrt(1 + n), n the iterations since the set of open tasks changed;
//   3. chooses its best task at these prices, argmin_k (c_rk + lambda_k) if below 0, else none;
//   4. broadcasts its prices, the last status it knows of every robot (its own: its choice,
//      the task it is committed to, whether it serves it) and the tasks it knows done.
//
// When the market has looked settled (no task chosen twice, none with a price chosen by
// nobody) for `commit_after` seconds, the robot commits to its choice (or moves or drops its
// commitment, when its choice has changed): it drives to the task
// and, once within its radius, serves it for its duration; the task is then done, and leaves
// the problem. It gives its task up when it can no longer finish it in time, and when it hears
// that another robot serves it (who began first keeps it). An uncommitted robot steps out of
// the task circles it stands in. docs/examples/task-assignment.md has the details.
//
// With `world_tasks: true` the robot also reads the board the simulator's `tasks` world
// plugin publishes (plugins/world/tasks), past the channel: a task it says is done is done
// for this robot at once, however far the doer is (and counted in this robot's metrics when
// the simulator says this robot did it); a task it says another robot serves (one committed
// to it) is that robot's, the simulator's choice replacing the robots' own rule of who began
// first. Without the plugin, or on real robots, the law runs on its robots' messages alone.
//
// Battery: when the behaviour has a state `charge` (its dynamics drain and fill it) and a
// command `charging`, a robot whose charge falls below recharge_below leaves its task, drives
// to the nearest of the WORLD's CHARGERS and sets charging = 1 there until its charge reaches
// recharge_to, then comes back to the market. At zero charge it stops where it is.
//
// Parameters:
//   speed           (required)  m/s: top speed, and the speed of the cost's travel times
//   cost            1    cost factor (per second of travel)
//   step            2    alpha_0, in cost units
//   period          0.1  seconds between two iterations (and broadcasts)
//   commit_after    1    seconds the market must look settled before the robot commits
//   memory          1    seconds a robot's status and prices count after it sent them
//   inertia         0.5  probability of keeping the last choice, at an iteration where
//                        another is better (drawn from the agent's seed)
//   topic           "task_assignment"
//   recharge_below  0.2  with a battery: the charge below which the robot goes to recharge
//   recharge_to     1    with a battery: the charge at which it leaves the charger
//   dock_radius     0.5  with a battery: m from a charger within which it charges
//   world_tasks     false  read the board of the `tasks` world plugin (simulation only)
//   world_topic     "tasks"  the topic of that board
//   k_v, k_w, w_max, tolerance   the steering (as go_to_goal; v_max is `speed`)
// States x, y, theta and commands v, w are required. Metrics: tasks_done, value_collected,
// distance_travelled, recharges, assignment_changes, assigned_task (the task index committed
// to, -1 for none) and the series price_disagreement (each second, the largest difference
// between this robot's price of an open task and a neighbour's). Drawings: assignment (a line
// to its task or charger) and, without world_tasks (the world plugin draws them then), tasks
// as this robot knows them and chargers.
#include <tasks/task_board.hpp>
#include <tasks/task_messages.hpp>

#include <ascari/neighbours.hpp>
#include <ascari/periodic.hpp>
#include <ascari/steering.hpp>
#include <ascari/transceiver.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace task_assignment {
namespace {

double required_number(const ascari::Parameters& p, std::string_view key, double lo, double hi) {
  p.get<double>(key);  // a missing key fails here, naming the agent
  return p.number_in(key, 0, lo, hi);
}

class TaskAssignment : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() {
    std::vector<ascari::ParameterDescription> parameters = ascari::Steering::parameters(
        {{"speed", "", "top speed (m/s), and the speed of the travel times in the costs"},
         {"cost", "1", "cost factor: a task costs cost * distance / speed - its value"},
         {"step", "2", "initial subgradient step alpha_0 (cost units); alpha_n = step / sqrt(1 + n)"},
         {"period", "0.1", "seconds between iterations (and broadcasts), > 0"},
         {"commit_after", "1", "seconds the market must look settled (no task chosen twice, none priced and unchosen) before the robot commits to its choice"},
         {"memory", "1", "seconds a robot's status and prices count after it sent them (> 0)"},
         {"inertia", "0.5", "probability of keeping the last choice when another is better (in [0, 0.99]): breaks ties"},
         {"topic", "task_assignment", "topic of the broadcasts"},
         {"recharge_below", "0.2", "with a state charge: the charge below which the robot goes to recharge"},
         {"recharge_to", "1", "with a state charge: the charge at which it leaves the charger"},
         {"dock_radius", "0.5", "with a state charge: distance (m) to a charger within which it charges"},
         {"world_tasks", "false", "read the task board the simulator's tasks world plugin publishes: done, and who serves, from the true states"},
         {"world_topic", "tasks", "with world_tasks: the topic of that board"}},
        "distance (m) to the target at which to stop");
    // The top speed is `speed`: it is in the costs too.
    std::erase_if(parameters, [](const ascari::ParameterDescription& d) { return d.name == "v_max"; });
    return {"task_assignment", "1.0",
            "Distributed task assignment by a dual subgradient method: robots average task prices with their "
            "neighbours, step them by the total subgradient of every robot's choice, and serve their choice once "
            "the market is settled; WORLD TASKS appear, change value and expire; a robot low on charge (a state "
            "charge) recharges at the WORLD's CHARGERS first.",
            parameters};
  }

  void init(ascari::AgentSetup& agent) override {
    agent_ = &agent;
    seed_ = agent.seed();
    const ascari::Parameters& p = agent.parameters();
    speed_ = required_number(p, "speed", 1e-9, 1e9);
    cost_ = p.number_in("cost", 1, 0, 1e9);
    step_ = p.number_in("step", 2, 1e-12, 1e12);
    update_ = ascari::Periodic(p.number_in("period", 0.1, 1e-9, 1e12));
    commit_after_ = p.number_in("commit_after", 1, 0, 1e12);
    memory_ = p.number_in("memory", 1, 1e-9, 1e12);
    inertia_ = p.number_in("inertia", 0.5, 0, 0.99);
    steering_ = ascari::Steering::from(p);
    steering_.v_max = speed_;

    const ascari::Parameters& world = agent.world();
    const ascari::Value* tasks = world.find("TASKS");
    if (!tasks) throw ascari::ParameterError("task_assignment: the WORLD has no TASKS (a list of {name, at: [x, y], value, ...})");
    board_ = TaskBoard(parse_tasks(*tasks));

    x_ = agent.state("x");
    y_ = agent.state("y");
    theta_ = agent.state("theta");
    v_ = agent.command("v");
    w_ = agent.command("w");
    const std::vector<std::string>& states = agent.state_names();
    battery_ = std::find(states.begin(), states.end(), "charge") != states.end();
    if (battery_) {
      charge_ = agent.state("charge");
      charging_ = agent.command("charging");
      recharge_below_ = p.number_in("recharge_below", 0.2, 0, 1e12);
      recharge_to_ = p.number_in("recharge_to", 1, 0, 1e12);
      if (!(recharge_to_ > recharge_below_))
        p.value().at(p.contains("recharge_to") ? "recharge_to" : "recharge_below")
            .fail("recharge_to (" + ascari::Value::format_number(recharge_to_) + ") must be above recharge_below (" +
                  ascari::Value::format_number(recharge_below_) + ")");
      dock_radius_ = p.number_in("dock_radius", 0.5, 1e-9, 1e12);
      const ascari::Value* chargers = world.find("CHARGERS");
      if (!chargers)
        throw ascari::ParameterError("agent '" + agent.name() +
                                     "' has a state 'charge', but the WORLD has no CHARGERS (a list of [x, y])");
      chargers_ = parse_chargers(*chargers);
      if (chargers_.empty()) chargers->fail("CHARGERS: expected at least one [x, y]");
    } else {
      for (const char* key : {"recharge_below", "recharge_to", "dock_radius"})
        if (const ascari::Value* v = p.find(key))
          v->fail(std::string(key) + ": the behaviour '" + agent.behavior() + "' has no state 'charge', so no battery");
    }

    const std::vector<std::string>& agents = agent.agents();
    id_ = static_cast<std::uint32_t>(std::find(agents.begin(), agents.end(), agent.name()) - agents.begin());
    channel_ = std::make_unique<ascari::Transceiver<Bid>>(agent, p.get<std::string>("topic", "task_assignment"));
    neighbours_.reserve(8);
    world_tasks_ = p.get<bool>("world_tasks", false);
    if (world_tasks_) {
      world_board_ = std::make_unique<ascari::Receiver<TaskStates>>(agent, p.get<std::string>("world_topic", "tasks"));
    } else if (const ascari::Value* v = p.find("world_topic")) {
      v->fail("world_topic: only with world_tasks: true");
    }

    // The world plugin draws the tasks and the chargers, when there is one.
    if (!world_tasks_) {
      ascari::Drawing& chargers = agent.drawings().layer("chargers");
      chargers.clear();
      for (const auto& c : chargers_) {
        chargers.circle({c[0], c[1]}, dock_radius_, ascari::Color{120, 200, 120, 160}, true);
        chargers.text({c[0], c[1]}, "charger", ascari::Color{30, 100, 30});
      }
    }
    reset();
  }

  void control(ascari::ControlStep& step) override {
    const double t = step.time(), x = step.state(x_), y = step.state(y_);
    const std::vector<ascari::Message<Bid>>& heard = channel_->receive();
    for (const ascari::Message<Bid>& m : heard) hear(m.data);
    neighbours_.hear(heard);
    if (world_board_)
      for (const ascari::Message<TaskStates>& m : world_board_->receive()) hear_world(m.data);
    neighbours_.forget_older_than(t, memory_);

    if (has_last_) travelled_ += std::hypot(x - last_x_, y - last_y_);
    last_x_ = x;
    last_y_ = y;
    has_last_ = true;
    agent_->metrics().set("distance_travelled", travelled_);

    if (battery_) watch_battery(step, x, y);
    if (update_.due(t)) {
      iterate(t, x, y);
      draw(t, x, y);
    }
    serve(t, x, y);
    drive(step, t, x, y);
    agent_->metrics().set("assigned_task", claim_);
  }

  void reset() override {
    const std::size_t n = board_.size();
    random_.seed(seed_);
    board_.forget();
    prices_.assign(n, 0.0);
    open_.assign(n, 0);
    iterations_ = 0;
    choice_ = claim_ = -1;
    settled_since_ = 0;
    serving_since_ = -1;
    recharging_ = docked_ = false;
    travelled_ = 0;
    has_last_ = false;
    update_.reset();
    report_.reset();
    disagreement_ = 0;
    neighbours_.clear();
    robots_.assign(agent_->agents().size(), Status{});
    world_ = TaskStates{};
    world_seen_ = false;
    drawn_.clear();
    ascari::Metrics& m = agent_->metrics();
    m.clear();
    // Every robot reports every figure, zeros too, so that means and sums count them all.
    for (const char* name : {"tasks_done", "value_collected", "distance_travelled", "recharges", "assignment_changes"}) m.add(name, 0);
    m.set("assigned_task", -1);
    if (!world_tasks_) agent_->drawings().layer("tasks").clear();
    agent_->drawings().layer("assignment").clear();
  }

private:
  void iterate(double t, double x, double y) {
    const std::size_t n = board_.size();
    bool changed = false;
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint8_t open = board_.open(k, t);
      changed = changed || open != open_[k];
      open_[k] = open;
    }
    // A new problem: the prices have to move again, from where they are.
    if (changed) iterations_ = 0;
    const double alpha = step_ / std::sqrt(1.0 + static_cast<double>(iterations_++));

    average_ = prices_;
    for (const auto& neighbour : neighbours_)
      for (std::size_t k = 0; k < n; ++k) {
        average_[k] += neighbour.data.prices[k];
        if (open_[k]) disagreement_ = std::max(disagreement_, std::abs(neighbour.data.prices[k] - prices_[k]));
      }
    // Once a second, not at every iteration: the series stays small in the --stats file.
    if (report_.due(t)) {
      agent_->metrics().sample("price_disagreement", t, disagreement_);
      disagreement_ = 0;
    }
    subgradient_.assign(n, -1.0);
    for (std::size_t j = 0; j < robots_.size(); ++j)
      if (const int c = counted(j, t); c >= 0 && static_cast<std::size_t>(c) < n) subgradient_[c] += 1;
    const double weight = 1.0 / static_cast<double>(1 + neighbours_.size());
    // Settled, as far as this robot can tell: no task chosen twice, and none that has a price
    // left unchosen (the fixed point of the iteration, where the choices are an optimum).
    bool settled = true;
    for (std::size_t k = 0; k < n; ++k) {
      prices_[k] = open_[k] ? std::max(0.0, weight * average_[k] + alpha * subgradient_[k]) : 0.0;
      settled = settled && (!open_[k] || subgradient_[k] == 0 || (subgradient_[k] < 0 && prices_[k] == 0));
    }

    int choice = serving_since_ >= 0 ? claim_ : recharging_ ? -1 : best_response(t, x, y);
    // Robots alike would switch together, back and forth, for ever: each keeps its last
    // choice, while it still can, with probability `inertia`.
    if (choice != choice_ && serving_since_ < 0 && !recharging_ && (choice_ < 0 || std::isfinite(offer(choice_, t, x, y))) &&
        static_cast<double>(random_() >> 11) * 0x1p-53 < inertia_)
      choice = choice_;
    if (choice != choice_ || !settled) settled_since_ = t;
    choice_ = choice;
    // Only a settled market moves the commitment: while the prices are still being found a
    // better task now is often not better in the end, and the way driven would be lost.
    if (claim_ != choice_ && t - settled_since_ + time_tolerance >= commit_after_) {
      claim_ = choice_;
      agent_->metrics().add("assignment_changes");
    }

    robots_[id_] = {t, choice_, claim_, serving_since_};
    bid_.prices = prices_;
    bid_.robots = robots_;
    bid_.done = board_.done_flags();
    channel_->send(bid_);
  }

  // c_rk + lambda_k, or infinity for a task not open, served by another, or not to be
  // finished before its deadline.
  double offer(std::size_t k, double t, double x, double y) const {
    const Task& task = board_[k];
    const double travel = std::hypot(task.x - x, task.y - y) / speed_, finish = t + travel + task.duration;
    if (!board_.open(k, t) || finish > task.deadline || served_by_other(k, t)) return std::numeric_limits<double>::infinity();
    return cost_ * travel - task.value_at(finish) + prices_[k];
  }

  int best_response(double t, double x, double y) const {
    int best = -1;
    double best_offer = 0;  // doing nothing
    for (std::size_t k = 0; k < board_.size(); ++k)
      if (const double c = offer(k, t, x, y); c < best_offer) {
        best = static_cast<int>(k);
        best_offer = c;
      }
    return best;
  }

  void hear(const Bid& bid) {
    if (bid.prices.size() != board_.size() || bid.robots.size() != robots_.size())
      throw std::runtime_error("a robot on topic '" + channel_->topic() + "' reports " + std::to_string(bid.prices.size()) +
                               " tasks and " + std::to_string(bid.robots.size()) + " agents, this one has " +
                               std::to_string(board_.size()) + " and " + std::to_string(robots_.size()) +
                               ": every robot must run the same world");
    board_.merge_done(bid.done);
    for (std::size_t j = 0; j < robots_.size(); ++j)
      if (j != id_ && bid.robots[j].at > robots_[j].at) robots_[j] = bid.robots[j];
  }

  // The simulator's board: its done tasks are done here, and counted as this robot's when it
  // did them (the simulator may see a service end before this robot does: it counts from the
  // moment the robot entered the circle).
  void hear_world(const TaskStates& board) {
    if (board.tasks.size() != board_.size() || board.claims.size() != robots_.size())
      throw std::runtime_error("the world's board on topic '" + world_board_->topic() + "' has " + std::to_string(board.tasks.size()) +
                               " tasks and " + std::to_string(board.claims.size()) + " agents, this robot has " +
                               std::to_string(board_.size()) + " and " + std::to_string(robots_.size()));
    world_ = board;
    world_seen_ = true;
    for (std::size_t k = 0; k < board_.size(); ++k) {
      const TaskState& s = world_.tasks[k];
      if (s.task_phase() != TaskPhase::done || board_.done(k)) continue;
      board_.set_done(k);
      if (s.by != static_cast<std::int32_t>(id_)) continue;
      agent_->metrics().add("tasks_done");
      agent_->metrics().add("value_collected", s.value);
      if (claim_ == static_cast<int>(k)) {
        claim_ = -1;
        serving_since_ = -1;
      }
    }
  }

  // What another robot said, recently enough to count.
  bool fresh(std::size_t j, double t) const { return j != id_ && robots_[j].at >= 0 && t - robots_[j].at <= memory_; }

  // The task robot j stands for in the subgradient: its last choice while that is news, then,
  // out of range, the task it is committed to (it is likely to be doing it still).
  int counted(std::size_t j, double t) const {
    const Status& s = robots_[j];
    return j == id_ || fresh(j, t) ? s.choice : s.claim;
  }

  // Another robot serves task k, and this one does not, or began after it (or at the same
  // time, with a higher agent id). With the world's board: the robot the simulator sees in
  // the circle, when it is committed to the task (not one passing by), and is not this one.
  bool served_by_other(std::size_t k, double t) const {
    const int task = static_cast<int>(k);
    if (world_seen_) {
      const TaskState& s = world_.tasks[k];
      const auto by = static_cast<std::size_t>(s.by);
      return s.task_phase() == TaskPhase::serving && s.by >= 0 && by != id_ && by < world_.claims.size() && world_.claims[by] == task;
    }
    const bool mine = claim_ == task && serving_since_ >= 0;
    for (std::size_t j = 0; j < robots_.size(); ++j) {
      const Status& s = robots_[j];
      if (fresh(j, t) && s.claim == task && s.serving_since >= 0 &&
          (!mine || s.serving_since < serving_since_ || (s.serving_since == serving_since_ && j < id_)))
        return true;
    }
    return false;
  }

  void serve(double t, double x, double y) {
    if (claim_ < 0) return;
    const bool lost = serving_since_ < 0 ? !std::isfinite(offer(claim_, t, x, y)) : !board_.open(claim_, t) || served_by_other(claim_, t);
    if (lost) {
      release();
      return;
    }
    const Task& task = board_[claim_];
    if (serving_since_ < 0) {
      if (!task.contains(x, y)) return;
      serving_since_ = t;
    }
    if (!served_long_enough(task, serving_since_, t)) return;
    board_.set_done(claim_);
    agent_->metrics().add("tasks_done");
    agent_->metrics().add("value_collected", task.value_at(t));
    claim_ = -1;
    serving_since_ = -1;
  }

  void release() {
    claim_ = -1;
    serving_since_ = -1;
    agent_->metrics().add("assignment_changes");
  }

  void watch_battery(ascari::ControlStep& step, double x, double y) {
    const double charge = step.state(charge_);
    if (!recharging_ && charge < recharge_below_) {
      recharging_ = true;
      if (claim_ >= 0) release();
      charger_ = 0;
      for (std::size_t c = 1; c < chargers_.size(); ++c)
        if (std::hypot(chargers_[c][0] - x, chargers_[c][1] - y) < std::hypot(chargers_[charger_][0] - x, chargers_[charger_][1] - y))
          charger_ = c;
      agent_->metrics().add("recharges");
    }
    docked_ = recharging_ && std::hypot(chargers_[charger_][0] - x, chargers_[charger_][1] - y) < dock_radius_;
    if (docked_ && charge >= recharge_to_) recharging_ = docked_ = false;
    step.command(charging_, docked_ ? 1.0 : 0.0);
  }

  void drive(ascari::ControlStep& step, double t, double x, double y) {
    const double theta = step.state(theta_);
    ascari::UnicycleCommand u;
    if (battery_ && step.state(charge_) <= 0) {
      // Flat: it stays where it is.
    } else if (recharging_) {
      if (!docked_) u = steering_.toward(x, y, theta, chargers_[charger_][0], chargers_[charger_][1]);
    } else if (claim_ >= 0) {
      if (serving_since_ < 0) u = steering_.toward(x, y, theta, board_[claim_].x, board_[claim_].y);
    } else if (const std::optional<ascari::Point> out = way_out(t, x, y, theta)) {
      u = steering_.toward(x, y, theta, out->x, out->y);
    }
    step.command(v_, u.v);
    step.command(w_, u.w);
  }

  // Out of the first task circle this robot stands in (but for the task it may be about to
  // commit to, unless another robot serves it), so that it leaves the place free and never
  // seems to serve a task it does not: straight away from the centre, to half a radius out.
  std::optional<ascari::Point> way_out(double t, double x, double y, double theta) const {
    for (std::size_t k = 0; k < board_.size(); ++k) {
      const Task& task = board_[k];
      const double dx = x - task.x, dy = y - task.y, d = std::hypot(dx, dy);
      if (d >= task.radius || (static_cast<int>(k) == choice_ && !served_by_other(k, t))) continue;
      const double ux = d > 1e-6 ? dx / d : std::cos(theta), uy = d > 1e-6 ? dy / d : std::sin(theta);
      return ascari::Point{task.x + 1.5 * task.radius * ux, task.y + 1.5 * task.radius * uy};
    }
    return std::nullopt;
  }

  // How a task is drawn, from what this robot knows of it.
  TaskPhase look(std::size_t k, double t) const {
    const Task& task = board_[k];
    if (board_.done(k)) return TaskPhase::done;
    if (t < task.appear) return TaskPhase::waiting;
    if (t >= task.deadline) return TaskPhase::expired;
    const int kk = static_cast<int>(k);
    if (claim_ == kk && serving_since_ >= 0) return TaskPhase::serving;
    TaskPhase out = claim_ == kk ? TaskPhase::taken : TaskPhase::open;
    for (std::size_t j = 0; j < robots_.size(); ++j)
      if (fresh(j, t) && robots_[j].claim == kk) out = std::max(out, robots_[j].serving_since >= 0 ? TaskPhase::serving : TaskPhase::taken);
    return out;
  }

  void draw(double t, double x, double y) {
    if (!world_tasks_) draw_tasks(t);
    ascari::Drawing& line = agent_->drawings().layer("assignment");
    if (line.shapes().empty() && claim_ < 0 && !recharging_) return;
    line.clear();
    if (recharging_)
      line.line({x, y}, {chargers_[charger_][0], chargers_[charger_][1]}, ascari::Color{60, 170, 80}, 2);
    else if (claim_ >= 0)
      line.line({x, y}, {board_[claim_].x, board_[claim_].y}, ascari::Color{240, 150, 30}, 2);
  }

  void draw_tasks(double t) {
    looks_.resize(board_.size());
    for (std::size_t k = 0; k < board_.size(); ++k) looks_[k] = look(k, t);
    if (looks_ == drawn_) return;
    drawn_ = looks_;
    ascari::Drawing& layer = agent_->drawings().layer("tasks");
    layer.clear();
    for (std::size_t k = 0; k < board_.size(); ++k) {
      const Task& task = board_[k];
      layer.circle({task.x, task.y}, task.radius, phase_color(looks_[k]), phase_filled(looks_[k]), 2);
      layer.text({task.x, task.y + task.radius}, task.name, phase_color(looks_[k]));
    }
  }

  ascari::AgentSetup* agent_ = nullptr;
  double speed_ = 1, cost_ = 1, step_ = 2, commit_after_ = 1, memory_ = 1, inertia_ = 0.5;
  std::uint64_t seed_ = 0;
  std::mt19937_64 random_;
  ascari::Periodic update_;
  ascari::Steering steering_;
  TaskBoard board_{{}};
  std::vector<std::array<double, 2>> chargers_;
  bool battery_ = false;
  double recharge_below_ = 0.2, recharge_to_ = 1, dock_radius_ = 0.5;
  ascari::StateId x_{}, y_{}, theta_{}, charge_{};
  ascari::CommandId v_{}, w_{}, charging_{};
  std::uint32_t id_ = 0;
  std::unique_ptr<ascari::Transceiver<Bid>> channel_;
  bool world_tasks_ = false;
  std::unique_ptr<ascari::Receiver<TaskStates>> world_board_;  // with world_tasks
  TaskStates world_;                                            // the last board heard
  bool world_seen_ = false;
  ascari::Neighbours<Bid> neighbours_;  // for their prices
  std::vector<Status> robots_;           // by agent id; this robot's own as last broadcast

  // The market.
  std::vector<double> prices_, average_, subgradient_;
  std::vector<std::uint8_t> open_;  // at the last iteration
  std::uint64_t iterations_ = 0;    // since the open tasks last changed
  ascari::Periodic report_{1.0};
  double disagreement_ = 0;  // the largest difference with a neighbour's price of an open task, since the last report
  int choice_ = -1, claim_ = -1;
  double settled_since_ = 0;  // since when choice_ has held with the market settled
  double serving_since_ = -1;
  Bid bid_;  // reused: its vectors keep their room

  // The robot.
  bool recharging_ = false, docked_ = false;
  std::size_t charger_ = 0;
  double travelled_ = 0, last_x_ = 0, last_y_ = 0;
  bool has_last_ = false;
  std::vector<TaskPhase> looks_, drawn_;  // what the tasks layer shows
};

}  // namespace
}  // namespace task_assignment

ASCARI_PLUGIN(task_assignment::TaskAssignment)

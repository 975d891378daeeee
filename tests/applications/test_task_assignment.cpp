// The bundled task_assignment control law in whole runs: on small instances the assignment
// the robots agree on is the brute-force optimum, with ideal and with lossy communication, and
// with robots that hear each other only through a third; no task is ever served by two robots
// at once, judged from the true states (a robot arriving at a task another serves gives way);
// tasks that appear late are done, tasks past their deadline or worth nothing by then are not;
// a robot low on charge recharges first; bad TASKS and parameters are refused at their place
// in the config; two runs are the same. With the simulator's `tasks` world plugin: its done and
// expired agree with a check of the true states of our own, robots out of range of the doer
// learn at once that a task is done, the bundled config serves no task twice, bad TASKS are
// refused through the plugin too, and agents in processes do what agents in threads do.
#include "engine.hpp"
#include "process.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

using namespace ascari;

namespace {

struct Robot {
  double x, y, speed, cost;
  std::string extra = {};  // more keys of its AGENTS entry
  double charge = 1;       // with the behaviour battery_bot
};
struct Job {
  double x, y, value;
  std::string extra = {};  // more keys of its TASKS entry
};

std::string num(double x) { return Value::format_number(x); }

const std::string behaviours = R"(  BEHAVIORS:
  - name: bot
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  - name: battery_bot
    states: [x, y, theta, charge]
    control_commands: [v, w, charging]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w', charge: 'charging*0.2 - (1 - charging)*(0.01*abs(v) + 0.001)'}
)";

// Robots r0, r1, ... and tasks t0, t1, ... (radius 0.5, served in 3 s unless `extra` says
// otherwise).
std::string world_text(const std::vector<Robot>& robots, const std::vector<Job>& jobs, const std::string& communication = "",
                       const std::string& more_world = "", const std::string& behaviour = "bot") {
  std::string s = "WORLD:\n  TIME_STEP: 0.05\n  CONTROL_PERIOD: 0.1\n  SEED: 3\n" + more_world + "  TASKS:\n";
  for (std::size_t k = 0; k < jobs.size(); ++k)
    s += "  - {name: t" + std::to_string(k) + ", at: [" + num(jobs[k].x) + ", " + num(jobs[k].y) + "], value: " + num(jobs[k].value) +
         (jobs[k].extra.find("duration") == std::string::npos ? ", duration: 3" : "") + jobs[k].extra + "}\n";
  s += behaviours + "  AGENTS:\n";
  for (std::size_t r = 0; r < robots.size(); ++r)
    s += "  - {agent: r" + std::to_string(r) + ", BEHAVIOR: " + behaviour + ", CONTROLLER: task_assignment, INITIAL: {x: " +
         num(robots[r].x) + ", y: " + num(robots[r].y) + ", theta: 0" + (behaviour == "bot" ? "" : ", charge: " + num(robots[r].charge)) +
         "}, speed: " + num(robots[r].speed) + ", cost: " + num(robots[r].cost) + robots[r].extra + "}\n";
  if (!communication.empty()) s += "  COMMUNICATION:\n" + communication;
  return s;
}

// When each robot stayed inside each task's circle for at least the task's duration, from
// the true states: what serving a task looks like from outside.
class ServiceWatch {
public:
  struct Service {
    std::size_t robot;
    double from, to;
  };
  struct Spot {
    double x, y, radius, duration;
  };

  ServiceWatch(const std::vector<Job>& jobs, std::size_t robots, double radius, double duration)
      : ServiceWatch(spots(jobs, radius, duration), robots) {}
  ServiceWatch(std::vector<Spot> spots, std::size_t robots)
      : spots_(std::move(spots)), inside_since_(robots, std::vector<double>(spots_.size(), -1)), services_(spots_.size()) {}

  void update(const StateDatabase& db) {
    for (std::size_t r = 0; r < inside_since_.size(); ++r)
      for (std::size_t k = 0; k < spots_.size(); ++k) {
        double& since = inside_since_[r][k];
        const bool inside = std::hypot(db.state(r)[0] - spots_[k].x, db.state(r)[1] - spots_[k].y) < spots_[k].radius;
        if (inside && since < 0) since = db.time();
        if (!inside && since >= 0) close(r, k, db.time());
      }
  }
  void finish(double t) {
    for (std::size_t r = 0; r < inside_since_.size(); ++r)
      for (std::size_t k = 0; k < spots_.size(); ++k)
        if (inside_since_[r][k] >= 0) close(r, k, t);
  }
  const std::vector<Service>& of(std::size_t task) const { return services_[task]; }
  // Two services of one task by two robots that overlap in time, as "task k: r0 and r1".
  std::string overlaps() const {
    std::string out;
    for (std::size_t k = 0; k < services_.size(); ++k)
      for (const Service& a : services_[k])
        for (const Service& b : services_[k])
          if (a.robot < b.robot && a.from < b.to && b.from < a.to)
            out += "task " + std::to_string(k) + ": r" + std::to_string(a.robot) + " and r" + std::to_string(b.robot) + "; ";
    return out;
  }

  // The number of such pairs.
  std::size_t overlap_count() const {
    std::size_t n = 0;
    for (const std::vector<Service>& task : services_)
      for (const Service& a : task)
        for (const Service& b : task) n += a.robot < b.robot && a.from < b.to && b.from < a.to;
    return n;
  }

private:
  static std::vector<Spot> spots(const std::vector<Job>& jobs, double radius, double duration) {
    std::vector<Spot> out;
    for (const Job& j : jobs) out.push_back({j.x, j.y, radius, duration});
    return out;
  }
  void close(std::size_t r, std::size_t k, double t) {
    double& since = inside_since_[r][k];
    if (t - since >= spots_[k].duration - 1e-9) services_[k].push_back({r, since, t});
    since = -1;
  }

  std::vector<Spot> spots_;
  std::vector<std::vector<double>> inside_since_;
  std::vector<std::vector<Service>> services_;
};

struct Simulation {
  explicit Simulation(const std::string& yaml) : Simulation(parse_world(yaml, "tasks.yaml", {})) {}
  explicit Simulation(WorldConfig world) : config(std::move(world)), plugins({ASCARI_PLUGIN_DIR}), engine(config, plugins, 1) {}

  double metric(std::size_t agent, const std::string& name) const {
    for (const auto& [n, v] : engine.control_law(agent)->metrics().values())
      if (n == name) return v;
    ADD_FAILURE() << "no metric " << name;
    return 0;
  }
  double total(const std::string& name) const {
    double sum = 0;
    for (std::size_t i = 0; i < engine.database().size(); ++i) sum += metric(i, name);
    return sum;
  }
  std::vector<int> assignment() const {
    std::vector<int> out;
    for (std::size_t i = 0; i < engine.database().size(); ++i) out.push_back(static_cast<int>(metric(i, "assigned_task")));
    return out;
  }
  double time() const { return engine.database().time(); }
  // A metric of the world plugin `tasks` (the first of WORLD_PLUGINS).
  double world_metric(const std::string& name) const {
    for (const auto& [n, v] : engine.world_plugins().at(0)->metrics().values())
      if (n == name) return v;
    ADD_FAILURE() << "no world metric " << name;
    return 0;
  }

  WorldConfig config;
  PluginLoader plugins;
  Engine engine;
};

// Every assignment of robots to tasks (or to none), each task to one robot at most, by cost.
struct Optimum {
  std::vector<int> assignment;
  double cost = std::numeric_limits<double>::infinity();
  double runner_up = std::numeric_limits<double>::infinity();  // the best other assignment
};

Optimum brute_force(const std::vector<Robot>& robots, const std::vector<Job>& jobs) {
  Optimum best;
  std::vector<int> a(robots.size(), -1);
  const auto visit = [&](auto& self, std::size_t r, double cost) -> void {
    if (r == robots.size()) {
      if (cost < best.cost) {
        best.runner_up = best.cost;
        best.cost = cost;
        best.assignment = a;
      } else {
        best.runner_up = std::min(best.runner_up, cost);
      }
      return;
    }
    for (int k = -1; k < static_cast<int>(jobs.size()); ++k) {
      if (k >= 0 && std::find(a.begin(), a.begin() + static_cast<long>(r), k) != a.begin() + static_cast<long>(r)) continue;
      a[r] = k;
      const double c = k < 0 ? 0 : robots[r].cost * std::hypot(jobs[k].x - robots[r].x, jobs[k].y - robots[r].y) / robots[r].speed - jobs[k].value;
      self(self, r + 1, cost + c);
    }
    a[r] = -1;
  };
  visit(visit, 0, 0);
  return best;
}

struct Instance {
  std::vector<Robot> robots;
  std::vector<Job> jobs;
  Optimum optimum;
};

// Two robots or more like the same task best: the prices have to settle who gets it.
bool contested(const Instance& i) {
  std::vector<int> favourite;
  for (const Robot& r : i.robots) {
    int best = -1;
    double best_cost = 0;
    for (std::size_t k = 0; k < i.jobs.size(); ++k) {
      const double c = r.cost * std::hypot(i.jobs[k].x - r.x, i.jobs[k].y - r.y) / r.speed - i.jobs[k].value;
      if (c < best_cost) best = static_cast<int>(k), best_cost = c;
    }
    if (best >= 0 && std::find(favourite.begin(), favourite.end(), best) != favourite.end()) return true;
    favourite.push_back(best);
  }
  return false;
}

// Random small instances, kept only when the optimum is clear (the runner-up at least 1
// cost unit worse): robots near the origin, tasks 6 to 16 m away.
std::vector<Instance> instances(int count) {
  std::mt19937 random(20240611);
  std::uniform_real_distribution<double> near(0, 4), far(6, 16), speed(0.5, 1.5), cost(0.5, 2), value(10, 40);
  std::vector<Instance> out;
  while (static_cast<int>(out.size()) < count) {
    Instance i;
    const int robots = 2 + static_cast<int>(out.size() % 2), jobs = 3 + static_cast<int>(out.size() / 2 % 2);
    for (int r = 0; r < robots; ++r) i.robots.push_back({near(random), near(random), speed(random), cost(random)});
    while (static_cast<int>(i.jobs.size()) < jobs) {
      const Job job{far(random), far(random), value(random)};
      if (std::all_of(i.jobs.begin(), i.jobs.end(), [&](const Job& j) { return std::hypot(j.x - job.x, j.y - job.y) > 2; })) i.jobs.push_back(job);
    }
    i.optimum = brute_force(i.robots, i.jobs);
    if (i.optimum.runner_up - i.optimum.cost >= 1 && contested(i)) out.push_back(std::move(i));
  }
  return out;
}

struct Outcome {
  std::vector<int> agreed;             // the assignment held when the first task got done
  std::optional<double> agreed_since;  // since when it was held
  double disagreement = 0;             // the largest price_disagreement any robot saw until then
  std::string overlaps;                // from ServiceWatch, over the whole run
  double done = 0;
};

// Runs until the first task is done (or `limit`), noting the assignment then and since when
// it held, then on to `limit` watching who serves what.
Outcome market(const Instance& i, const std::string& communication, double limit) {
  Simulation run(world_text(i.robots, i.jobs, communication));
  ServiceWatch watch(i.jobs, i.robots.size(), 0.5, 3);
  Outcome out;
  double first_done = limit;
  while (run.time() < limit - 1e-9) {
    run.engine.step();
    watch.update(run.engine.database());
    if (first_done < limit) continue;
    if (run.total("tasks_done") > 0) {
      first_done = run.time();
      continue;
    }
    const std::vector<int> a = run.assignment();
    if (a != out.agreed) {
      out.agreed = a;
      out.agreed_since = run.time();
    }
  }
  watch.finish(run.time());
  for (std::size_t r = 0; r < i.robots.size(); ++r)
    for (const Metrics::Series& series : run.engine.control_law(r)->metrics().series())
      for (const auto& [t, d] : series.samples)
        if (series.name == "price_disagreement" && t < first_done) out.disagreement = std::max(out.disagreement, d);
  out.overlaps = watch.overlaps();
  out.done = run.total("tasks_done");
  return out;
}

std::string describe(const std::vector<int>& a) {
  std::string s;
  for (int k : a) s += std::to_string(k) + " ";
  return s;
}

// "tasks.yaml:LINE:COLUMN" of the first `text` in `yaml`, plus `offset` columns.
std::string place(const std::string& yaml, const std::string& text, std::size_t offset = 0) {
  const std::size_t at = yaml.find(text);
  const std::size_t line_start = yaml.rfind('\n', at) + 1;
  const long line = 1 + std::count(yaml.begin(), yaml.begin() + static_cast<long>(at), '\n');
  return "tasks.yaml:" + std::to_string(line) + ":" + std::to_string(at - line_start + 1 + offset) + ":";
}

std::string init_error(const std::string& yaml) {
  try {
    Simulation run(yaml);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

const std::string lossy = "  - plugin: drop\n    probability: 0.3\n";

}  // namespace

TEST(TaskAssignment, SmallInstancesConvergeToTheBruteForceOptimumEvenUnderLosses) {
  double ideal_time = 0, lossy_time = 0, lossy_disagreement = 0;
  int n = 0;
  for (const Instance& i : instances(200)) {
    SCOPED_TRACE("instance " + std::to_string(n++) + ", optimum " + describe(i.optimum.assignment));
    const Outcome ideal = market(i, "", 40), lost = market(i, lossy, 40);
    EXPECT_EQ(ideal.agreed, i.optimum.assignment) << "ideal communication: agreed " << describe(ideal.agreed);
    EXPECT_EQ(lost.agreed, i.optimum.assignment) << "30 % lost: agreed " << describe(lost.agreed);
    ASSERT_TRUE(ideal.agreed_since && lost.agreed_since);
    ideal_time += *ideal.agreed_since;
    lossy_time += *lost.agreed_since;
    lossy_disagreement = std::max(lossy_disagreement, lost.disagreement);
    EXPECT_EQ(ideal.disagreement, 0) << "every robot has the same prices";
    EXPECT_EQ(ideal.overlaps, "");
    EXPECT_EQ(lost.overlaps, "");
    EXPECT_GT(ideal.done, 0);
    EXPECT_GT(lost.done, 0);
  }
  EXPECT_LT(ideal_time / n, 4) << "seconds to agree, on average";
  EXPECT_GT(lossy_time, ideal_time) << "losses slow the agreement down";
  EXPECT_GT(lossy_disagreement, 0) << "and the prices differ on the way";
}

TEST(TaskAssignment, ChoicesAreRelayedToRobotsOutOfRange) {
  // r0 and r2 do not hear each other, only r1 in the middle; both like t0 best, which r0 should
  // get, r2 making do with t1.
  const std::string hearing = ", COMMUNICATION_AREA: circle(3.5)";
  Instance i{{{0, 0, 1, 1, hearing}, {3, 0, 1, 1, hearing}, {6, 0, 1, 1.3, hearing}}, {{3, 10, 40}, {9, 12, 25}, {3, -8, 20}}, {}};
  i.optimum = brute_force(i.robots, i.jobs);
  ASSERT_EQ(i.optimum.assignment, (std::vector<int>{0, 2, 1}));
  const Outcome o = market(i, "  - plugin: range\n", 40);
  EXPECT_EQ(o.agreed, i.optimum.assignment) << "agreed " << describe(o.agreed);
  EXPECT_EQ(o.overlaps, "");
}

TEST(TaskAssignment, TasksAppearChangeValueAndExpire) {
  const std::vector<Job> jobs{{4, 0, 20},
                              {4, 4, 20, ", appear: 20, deadline: 80"},
                              {-6, 0, 30, ", deadline: 5"},                  // 6 s away: gone before anyone is done
                              {0, -6, 20, ", value_rate: -4"}};              // worth nothing by the time it would be done
  Simulation run(world_text({{0, 0, 1, 1}, {0, 4, 1, 1}}, jobs));
  ServiceWatch watch(jobs, 2, 0.5, 3);
  while (run.time() < 60 - 1e-9) {
    run.engine.step();
    watch.update(run.engine.database());
  }
  watch.finish(run.time());
  ASSERT_EQ(watch.of(0).size(), 1u);
  ASSERT_EQ(watch.of(1).size(), 1u);
  EXPECT_GE(watch.of(1)[0].from, 20) << "not before it appears";
  EXPECT_LT(watch.of(1)[0].from, 30);
  EXPECT_TRUE(watch.of(2).empty());
  EXPECT_TRUE(watch.of(3).empty());
  EXPECT_EQ(watch.overlaps(), "");
  EXPECT_EQ(run.total("tasks_done"), 2);
  EXPECT_DOUBLE_EQ(run.total("value_collected"), 40);

  // Each robot draws the tasks as it knows them: a circle and a name each, the done ones filled.
  const auto& layers = run.engine.control_law(0)->drawings().layers();
  const auto tasks = std::find_if(layers.begin(), layers.end(), [](const Drawing& d) { return d.name() == "tasks"; });
  ASSERT_NE(tasks, layers.end());
  ASSERT_EQ(tasks->shapes().size(), 8u);
  EXPECT_EQ(tasks->shapes()[0].kind, Shape::Kind::circle);
  EXPECT_TRUE(tasks->shapes()[0].filled) << "t0 done";
  EXPECT_TRUE(tasks->shapes()[2].filled) << "t1 done";
  EXPECT_FALSE(tasks->shapes()[4].filled) << "t2 expired";
  EXPECT_EQ(tasks->shapes()[7].text, "t3");
}

TEST(TaskAssignment, ATaskThatCannotBeDoneInTimeAnyMoreIsGivenUp) {
  // 4 m and 3 s of service: in time by the costs' straight line at 1 m/s, not once the robot,
  // facing away, has turned round.
  const std::vector<Job> jobs{{-4, 0, 20, ", deadline: 9"}};
  Simulation run(world_text({{0, 0, 1, 1}}, jobs));
  ServiceWatch watch(jobs, 1, 0.5, 3);
  while (run.time() < 20 - 1e-9) {
    run.engine.step();
    watch.update(run.engine.database());
  }
  watch.finish(run.time());
  EXPECT_EQ(run.metric(0, "assignment_changes"), 2) << "committed, then gave up";
  EXPECT_EQ(run.total("tasks_done"), 0);
  EXPECT_TRUE(watch.of(0).empty());
}

TEST(TaskAssignment, ARobotLowOnChargeRechargesBeforeItGoesOn) {
  // 0.01 per metre and 0.001 per second: below 0.2 after some 4.5 m of the 10 to the task.
  const std::vector<Job> jobs{{10, 0, 30}};
  Robot robot{0, 0, 1, 1, ", recharge_below: 0.2"};
  robot.charge = 0.25;
  Simulation run(world_text({robot}, jobs, "", "  CHARGERS: [[-3, 0], [20, 20]]\n", "battery_bot"));
  const StateDatabase& db = run.engine.database();
  double lowest = 1, docked_at = -1, done_at = -1, charge_when_done = -1;
  while (run.time() < 60 - 1e-9) {
    run.engine.step();
    const double x = db.state(0)[0], y = db.state(0)[1], charge = db.state(0)[3];
    lowest = std::min(lowest, charge);
    if (docked_at < 0 && std::hypot(x + 3, y) < 0.5) docked_at = run.time();
    if (done_at < 0 && run.total("tasks_done") > 0) {
      done_at = run.time();
      charge_when_done = charge;
    }
  }
  EXPECT_EQ(run.metric(0, "recharges"), 1);
  EXPECT_LT(lowest, 0.2);
  EXPECT_GT(lowest, 0.1);
  ASSERT_GT(docked_at, 0) << "went to the nearer charger";
  ASSERT_GT(done_at, docked_at) << "and did the task afterwards";
  EXPECT_GT(charge_when_done, 0.8) << "full before it left";
  EXPECT_GE(run.metric(0, "assignment_changes"), 3) << "committed, released to recharge, committed again";
  EXPECT_GT(run.metric(0, "distance_travelled"), 4 + 7 + 12);
}

TEST(TaskAssignment, ARobotArrivingAtATaskServedByAnotherGivesWay) {
  // They hear each other only within 1 m: both take the task, and meet there.
  const std::vector<Job> jobs{{0, 0, 30, ", duration: 5"}};
  const std::string hearing = ", COMMUNICATION_AREA: circle(1)";
  Simulation run(world_text({{-4, 0, 1, 1, hearing}, {6, 0, 1, 1, hearing}}, jobs, "  - plugin: range\n"));
  ServiceWatch watch(jobs, 2, 0.5, 5);
  bool both_committed = false;
  while (run.time() < 30 - 1e-9) {
    run.engine.step();
    watch.update(run.engine.database());
    both_committed = both_committed || run.assignment() == std::vector<int>{0, 0};
  }
  watch.finish(run.time());
  EXPECT_TRUE(both_committed);
  ASSERT_EQ(watch.of(0).size(), 1u);
  EXPECT_EQ(watch.of(0)[0].robot, 0u) << "the first to arrive";
  EXPECT_EQ(run.total("tasks_done"), 1);
  EXPECT_EQ(run.metric(1, "assignment_changes"), 2) << "committed, then gave way";
}

TEST(TaskAssignment, TwoRunsAreTheSame) {
  const Instance i = instances(3)[2];
  std::vector<double> states[2];  // every state of every robot at every step, then the changes
  for (std::vector<double>& s : states) {
    Simulation run(world_text(i.robots, i.jobs, lossy));
    while (run.time() < 30 - 1e-9) {
      run.engine.step();
      for (std::size_t a = 0; a < run.engine.database().size(); ++a)
        for (double x : run.engine.database().state(a)) s.push_back(x);
    }
    s.push_back(run.total("assignment_changes"));
  }
  ASSERT_EQ(states[0].size(), states[1].size());
  EXPECT_TRUE(states[0] == states[1]);
}

TEST(TaskAssignment, BadTasksAndParametersAreRefusedAtTheirPlace) {
  const std::vector<Robot> robots{{0, 0, 1, 1}};
  std::string yaml = world_text(robots, {{1, 2, 5, ", dedline: 3"}});
  std::string error = init_error(yaml);
  EXPECT_NE(error.find(place(yaml, "dedline: 3", 9) + " TASKS: unknown key 'dedline'"), std::string::npos) << error;

  yaml = world_text(robots, {{1, 2, 5, ", appear: 10, deadline: 5"}});
  error = init_error(yaml);
  EXPECT_NE(error.find(place(yaml, "deadline: 5", 10) + " TASKS: task 't0': deadline 5 is not after appear 10"), std::string::npos) << error;

  yaml = world_text(robots, {{1, 2, 5}});
  yaml.replace(yaml.find("at: [1, 2]"), 10, "at: [1]");
  error = init_error(yaml);
  EXPECT_NE(error.find(place(yaml, "[1]") + " expected a list of 2 items, got 1"), std::string::npos) << error;

  yaml = world_text(robots, {{1, 2, 5}});
  yaml.replace(yaml.find("speed: 1, "), 10, "");
  error = init_error(yaml);
  EXPECT_NE(error.find(place(yaml, "{agent: r0") + " agent 'r0': missing parameter 'speed'"), std::string::npos) << error;

  yaml = world_text(robots, {{1, 2, 5}}, "", "", "battery_bot");
  error = init_error(yaml);
  EXPECT_NE(error.find("agent 'r0' has a state 'charge', but the WORLD has no CHARGERS"), std::string::npos) << error;

  yaml = world_text({{0, 0, 1, 1, ", recharge_below: 0.3"}}, {{1, 2, 5}});
  error = init_error(yaml);
  EXPECT_NE(error.find(place(yaml, "0.3") + " recharge_below: the behaviour 'bot' has no state 'charge'"), std::string::npos) << error;
}

// ---------------------------------------------------------------------------------------------
// The simulator's `tasks` world plugin.

namespace {

const std::string tasks_plugin = "  WORLD_PLUGINS:\n  - plugin: tasks\n";
const std::string world_tasks = ", world_tasks: true";

// The tasks of a world's TASKS, read here on our own, with the documented defaults.
struct Spec {
  double x, y, radius, duration, appear, deadline, value, value_rate;
};
std::vector<Spec> specs_of(const WorldConfig& world) {
  std::vector<Spec> out;
  for (const Value& e : world.world.find("TASKS")->as_list()) {
    const auto number = [&](const char* key, double fallback) { return e.find(key) ? e.find(key)->as_number() : fallback; };
    const auto at = e.at("at").as<std::array<double, 2>>();
    out.push_back({at[0], at[1], number("radius", 0.5), number("duration", 0), number("appear", 0),
                   number("deadline", std::numeric_limits<double>::infinity()), e.at("value").as_number(), number("value_rate", 0)});
  }
  return out;
}
std::vector<ServiceWatch::Spot> spots_of(const std::vector<Spec>& specs) {
  std::vector<ServiceWatch::Spot> out;
  for (const Spec& s : specs) out.push_back({s.x, s.y, s.radius, s.duration});
  return out;
}

// The tasks' fate from the true states, judged our own way at each control step, before it
// runs: a task is done once some robot has been in its circle, while the task was open, for
// its duration; expired at its deadline otherwise.
class Referee {
public:
  Referee(std::vector<Spec> tasks, std::size_t robots)
      : tasks_(std::move(tasks)), since_(robots, std::vector<double>(tasks_.size(), -1)), done_at_(tasks_.size(), -1),
        expired_(tasks_.size(), false) {}

  void judge(const StateDatabase& db) {
    const double t = db.time();
    for (std::size_t k = 0; k < tasks_.size(); ++k) {
      const Spec& task = tasks_[k];
      if (done_at_[k] >= 0 || expired_[k] || t < task.appear) continue;
      if (t >= task.deadline) {
        expired_[k] = true;
        ++expired;
        continue;
      }
      for (std::size_t r = 0; r < since_.size(); ++r) {
        double& since = since_[r][k];
        if (std::hypot(db.state(r)[0] - task.x, db.state(r)[1] - task.y) >= task.radius) {
          since = -1;
          continue;
        }
        if (since < 0) since = t;
        if (done_at_[k] < 0 && t - since >= task.duration - 1e-9) {
          done_at_[k] = t;
          ++done;
          value += task.value + task.value_rate * (t - task.appear);
          latency += t - task.appear;
        }
      }
    }
  }
  double done_at(std::size_t k) const { return done_at_[k]; }
  bool expired_task(std::size_t k) const { return expired_[k]; }

  double done = 0, expired = 0, value = 0, latency = 0;

private:
  std::vector<Spec> tasks_;
  std::vector<std::vector<double>> since_;
  std::vector<double> done_at_;
  std::vector<bool> expired_;
};

const Drawing* layer_of(const Drawings& drawings, const std::string& name) {
  for (const Drawing& d : drawings.layers())
    if (d.name() == name) return &d;
  return nullptr;
}

struct Judged {
  std::string disagreements;  // steps where the plugin's counts differ from the referee's
  double done = 0, expired = 0;
  std::size_t overlaps = 0;
};

// Runs `run` until `limit`, the referee judging at each control step and the plugin's done
// and expired compared with it after each.
Judged judge_run(Simulation& run, double limit) {
  const std::vector<Spec> specs = specs_of(run.config);
  Referee referee(specs, run.engine.database().size());
  ServiceWatch watch(spots_of(specs), run.engine.database().size());
  Judged out;
  while (run.time() < limit - 1e-9) {
    const StateDatabase& db = run.engine.database();
    if (db.step() % run.config.control_every == 0) referee.judge(db);
    run.engine.step();
    watch.update(db);
    if (run.world_metric("done") != referee.done || run.world_metric("expired") != referee.expired)
      out.disagreements += "t = " + num(run.time()) + ": done " + num(run.world_metric("done")) + " vs " + num(referee.done) +
                           ", expired " + num(run.world_metric("expired")) + " vs " + num(referee.expired) + "; ";
  }
  watch.finish(run.time());
  EXPECT_NEAR(run.world_metric("value_collected"), referee.value, 1e-9);
  EXPECT_NEAR(run.world_metric("mean_latency"), referee.done > 0 ? referee.latency / referee.done : 0, 1e-9);
  // The world's drawing shows each task in its phase: done filled green, expired red.
  const Drawing* tasks = layer_of(run.engine.world_plugins().at(0)->drawings(), "tasks");
  EXPECT_TRUE(tasks && tasks->shapes().size() == 2 * specs.size());
  for (std::size_t k = 0; tasks && k < specs.size() && 2 * k < tasks->shapes().size(); ++k) {
    const Shape& circle = tasks->shapes()[2 * k];
    EXPECT_EQ(circle.filled, referee.done_at(k) >= 0) << "task " << k;
    if (referee.done_at(k) >= 0) {
      EXPECT_EQ(circle.color, (Color{60, 170, 80})) << "task " << k;
    } else if (referee.expired_task(k)) {
      EXPECT_EQ(circle.color, (Color{200, 60, 60})) << "task " << k;
    }
  }
  out.done = referee.done;
  out.expired = referee.expired;
  out.overlaps = watch.overlap_count();
  EXPECT_EQ(run.world_metric("double_service"), static_cast<double>(out.overlaps));
  return out;
}

}  // namespace

TEST(TasksWorld, DoneAndExpiredAgreeWithTheTrueStates) {
  const std::vector<Job> jobs{{4, 0, 20},
                              {4, 4, 20, ", appear: 20, deadline: 80"},
                              {-6, 0, 30, ", deadline: 5"},                              // expires undone
                              {0, -6, 20, ", value_rate: -4"},                           // never worth it
                              {-3, 3, 25, ", value_rate: -0.3, duration: 0, radius: 0.8"},  // done on arrival
                              {6, -4, 15, ", appear: 10, deadline: 30, duration: 2"}};
  // With and without the robots reading the board: the plugin judges the same either way.
  for (const std::string& extra : {world_tasks, std::string()}) {
    SCOPED_TRACE(extra.empty() ? "robots on their own" : "robots reading the board");
    const std::vector<Robot> robots{{0, 0, 1, 1, extra}, {0, 4, 1, 1, extra}, {2, -2, 0.8, 1, extra}};
    Simulation run(world_text(robots, jobs, lossy, tasks_plugin));
    const Judged j = judge_run(run, 60);
    EXPECT_EQ(j.disagreements, "");
    EXPECT_EQ(j.done, 4) << "t0, t1, t4, t5";
    EXPECT_EQ(j.expired, 1) << "t2";
    EXPECT_EQ(j.overlaps, 0u);
    EXPECT_EQ(run.world_metric("double_service"), 0);
    // The robots count what the simulator counts.
    EXPECT_EQ(run.total("tasks_done"), run.world_metric("done"));
    EXPECT_NEAR(run.total("value_collected"), run.world_metric("value_collected"), 1e-9);
    // One drawing of the tasks: the world's when the robots read its board, else each robot's.
    EXPECT_EQ(layer_of(run.engine.control_law(0)->drawings(), "tasks") != nullptr, extra.empty());
  }
}

TEST(TasksWorld, RobotsOutOfRangeOfTheDoerLearnFromTheSimulator) {
  // r0 next to t0, r1 far off: they hear each other only within 1 m, so both go for t0. On
  // their own r1 learns that r0 has it only when it gets there; with the board, as soon as r0
  // serves it.
  const std::vector<Job> jobs{{0, 0, 30}};
  const std::string hearing = ", COMMUNICATION_AREA: circle(1)";
  double pursued[2] = {0, 0}, travelled[2] = {0, 0}, served_from = 0, done_at = 0;
  for (int with = 0; with < 2; ++with) {
    const std::string extra = hearing + (with ? world_tasks : "");
    Simulation run(world_text({{-2, 0, 1, 1, extra}, {8, 0, 1, 1, extra}}, jobs, "  - plugin: range\n", tasks_plugin));
    ServiceWatch watch(jobs, 2, 0.5, 3);
    while (run.time() < 30 - 1e-9) {
      run.engine.step();
      watch.update(run.engine.database());
      if (run.metric(1, "assigned_task") == 0) pursued[with] = run.time();
    }
    watch.finish(run.time());
    travelled[with] = run.metric(1, "distance_travelled");
    ASSERT_FALSE(watch.of(0).empty());
    EXPECT_EQ(watch.of(0)[0].robot, 0u);
    served_from = watch.of(0)[0].from;
    done_at = served_from + 3;
    EXPECT_EQ(run.world_metric("done"), 1);
    if (with) {
      EXPECT_EQ(watch.of(0).size(), 1u) << "r1 never serves it";
      EXPECT_EQ(run.total("tasks_done"), 1);
    }
  }
  SCOPED_TRACE("r0 serves from t = " + num(served_from) + "; r1 pursues until " + num(pursued[0]) + " on its own, " + num(pursued[1]) +
               " with the board; drives " + num(travelled[0]) + " and " + num(travelled[1]) + " m");
  EXPECT_GT(pursued[0], done_at) << "on its own r1 goes on after t0 is done";
  EXPECT_LE(pursued[1], served_from + 0.3) << "with the board it stops two control steps after r0 is in";
  EXPECT_LT(travelled[1], travelled[0] / 2);
}

TEST(TasksWorld, WithTheBoardRobotsThatNeverHearEachOtherDoNotServeOneTaskTogether) {
  // Both take t0, which takes 5 s; r1 gets there while r0 serves it. On their own they both
  // serve it; with the board, r1 gives way.
  const std::vector<Job> jobs{{0, 0, 30, ", duration: 5"}};
  const std::string deaf = ", COMMUNICATION_AREA: circle(0.01)";
  for (int with = 0; with < 2; ++with) {
    SCOPED_TRACE(with ? "with the board" : "on their own");
    const std::string extra = deaf + (with ? world_tasks : "");
    Simulation run(world_text({{-3, 0, 1, 1, extra}, {0, 5, 1, 1, extra}}, jobs, "  - plugin: range\n", tasks_plugin));
    ServiceWatch watch(jobs, 2, 0.5, 5);
    while (run.time() < 30 - 1e-9) {
      run.engine.step();
      watch.update(run.engine.database());
    }
    watch.finish(run.time());
    EXPECT_EQ(run.world_metric("done"), 1);
    EXPECT_EQ(run.world_metric("double_service"), static_cast<double>(watch.overlap_count()));
    if (with) {
      EXPECT_EQ(watch.overlaps(), "");
      ASSERT_EQ(watch.of(0).size(), 1u);
      EXPECT_EQ(watch.of(0)[0].robot, 0u);
      EXPECT_EQ(run.total("tasks_done"), 1);
    } else {
      EXPECT_EQ(watch.overlap_count(), 1u) << "the limitation the board lifts";
    }
  }
}

TEST(TasksWorld, TheBundledConfigServesEveryTaskOnce) {
  Simulation run(load_world_file(std::string(ASCARI_TEST_DATA_DIR) + "/../configs/task-assignment.yaml"));
  ASSERT_EQ(run.config.world_plugins.size(), 1u);
  const Judged j = judge_run(run, 120);
  EXPECT_EQ(j.disagreements, "");
  EXPECT_EQ(j.done, 10);
  EXPECT_EQ(j.overlaps, 0u);
  EXPECT_EQ(run.world_metric("double_service"), 0);
  EXPECT_EQ(run.total("tasks_done"), 10);
  EXPECT_NEAR(run.total("value_collected"), run.world_metric("value_collected"), 1e-9);
  const Metrics& metrics = run.engine.world_plugins().at(0)->metrics();
  ASSERT_EQ(metrics.series().size(), 1u);
  EXPECT_EQ(metrics.series()[0].name, "open_tasks");
  EXPECT_EQ(metrics.series()[0].samples.size(), 120u) << "once a second";
}

TEST(TasksWorld, BadEntriesAreRefusedAtTheirPlaceThroughThePlugin) {
  // Robots with no control law: only the plugin reads TASKS.
  const auto bare = [](const std::string& tasks, const std::string& plugin_keys = "") {
    return "WORLD:\n  TIME_STEP: 0.1\n" + (tasks.empty() ? "" : "  TASKS:\n" + tasks) + behaviours +
           "  AGENTS:\n  - {agent: r0, BEHAVIOR: bot, INITIAL: {x: 0, y: 0, theta: 0}}\n" + tasks_plugin + plugin_keys;
  };
  std::string yaml = bare("  - {name: t0, at: [1, 2], value: 5, dedline: 3}\n");
  std::string error = init_error(yaml);
  EXPECT_NE(error.find("world plugin 'tasks'"), std::string::npos) << error;
  EXPECT_NE(error.find(place(yaml, "dedline: 3", 9) + " TASKS: unknown key 'dedline'"), std::string::npos) << error;

  yaml = bare("  - {name: t0, at: [1, 2], value: 5, radius: 0}\n");
  error = init_error(yaml);
  EXPECT_NE(error.find(place(yaml, "radius: 0", 8) + " TASKS: task 't0': radius must be > 0"), std::string::npos) << error;

  yaml = bare("  - {name: t0, at: [1, 2], value: 5}\n", "    perod: 2\n");
  error = init_error(yaml);
  EXPECT_NE(error.find(place(yaml, "perod: 2", 7) + " tasks: unknown parameter 'perod'"), std::string::npos) << error;

  yaml = bare("  - {name: t0, at: [1, 2], value: 5}\n", "    period: -1\n");
  error = init_error(yaml);
  EXPECT_NE(error.find(place(yaml, "period: -1", 8) + " period must be between 0 and"), std::string::npos) << error;

  error = init_error(bare(""));
  EXPECT_NE(error.find("the WORLD has no TASKS"), std::string::npos) << error;

  yaml = world_text({{0, 0, 1, 1, ", world_topic: board"}}, {{1, 2, 5}});
  error = init_error(yaml);
  EXPECT_NE(error.find(place(yaml, "board") + " world_topic: only with world_tasks: true"), std::string::npos) << error;
}

TEST(TasksWorld, TheServerReportsItsMetricsAndProcessesDoWhatThreadsDo) {
  const std::string config = std::string(ASCARI_TEST_DATA_DIR) + "/../configs/task-assignment.yaml";
  const std::string threads = test::temp_path("tasks-threads.csv"), processes = test::temp_path("tasks-processes.csv");
  const std::string stats = test::temp_path("tasks-stats.json");
  const test::ProcessResult t = test::run({ASCARI_BIN_DIR "/ascari-server", config, "--record", threads, "--stats", stats});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const std::string summary = t.out + t.err;
  EXPECT_NE(summary.find("metric tasks.done: 10\n"), std::string::npos) << summary;
  EXPECT_NE(summary.find("metric tasks.double_service: 0\n"), std::string::npos) << summary;
  EXPECT_NE(test::read_file(stats).find("\"tasks.value_collected\""), std::string::npos);
  const test::ProcessResult p = test::run({ASCARI_BIN_DIR "/ascari-launch", config, "--quiet", "--record", processes, "--process-agents", "all"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_TRUE(test::read_file(threads) == test::read_file(processes)) << "the records differ";
}

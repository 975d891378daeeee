// The bundled traffic_control control law and the traffic_map world plugin: the law's locking
// protocol alone against a network that loses, delays, reorders, repeats and relays anything;
// the plugin's ground truth (the resource each robot occupies, from its true position at every
// control step) against hand-computed numbers and against a brute-force count of the test's
// own; then whole runs on grid maps, where the plugin must count no conflict, for many seeds,
// losses and ranges, while a baseline that ignores the locks has conflicts; deadlocks
// measured; the bundled config the same in agent processes; and bad maps, agents and plugin
// parameters refused at their place in the config.
#include "engine.hpp"
#include "process.hpp"

#include "../../plugins/controllers/traffic_control/resource_locks.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

using namespace ascari;
using traffic::Claims;
using traffic::Resource;
using traffic::ResourceLocks;

namespace {

// ---- the protocol alone ------------------------------------------------------------------

struct FuzzOutcome {
  std::size_t violations = 0;  // (turn, resource) with two holders
  std::size_t acquisitions = 0;
};

// `agents` agents each hold one resource of their own at the start, then request random
// sets of resources, hold them a while, give them up one by one, and now and then withdraw a
// request. Every claim ever issued stays on the "network": each step an agent hears
// a few claims drawn from all of them, old or new, of anyone, repeated or not.
FuzzOutcome fuzz(unsigned seed, std::uint32_t agents, Resource resources, int steps) {
  std::mt19937_64 random(seed);
  const auto below = [&](std::uint64_t n) { return static_cast<std::size_t>(random() % n); };
  std::vector<ResourceLocks> locks;
  for (std::uint32_t k = 0; k < agents; ++k) locks.emplace_back(k, agents, std::vector<Resource>{k});
  std::vector<int> hold_until(agents, 0);
  std::vector<Claims> network;
  FuzzOutcome out;
  for (int step = 0; step < steps; ++step) {
    for (std::uint32_t k = 0; k < agents; ++k) {
      ResourceLocks& me = locks[k];
      for (int n = static_cast<int>(below(4)); n > 0 && !network.empty(); --n) {
        // Mostly recent claims (or nothing would ever be granted), but any old one too.
        const std::size_t recent = std::min<std::size_t>(network.size(), 3 * agents);
        me.hear(below(3) ? network[network.size() - 1 - below(recent)] : network[below(network.size())]);
      }
      if (me.pending()) {
        if (me.try_acquire()) {
          ++out.acquisitions;
          hold_until[k] = step + static_cast<int>(below(20));
        } else if (below(50) == 0) {
          me.withdraw();
        }
      } else if (!me.held().empty() && step >= hold_until[k]) {
        me.release(me.held()[below(me.held().size())]);
      } else if (below(3) == 0) {
        // Holding or not: the law asks for its next hop while it holds the last.
        std::vector<Resource> wanted{static_cast<Resource>(below(resources))};
        if (below(2)) wanted.push_back(static_cast<Resource>(below(resources)));
        me.request(wanted);
      }
      network.push_back(me.issue());
      std::vector<int> holders(resources, 0);
      for (const ResourceLocks& l : locks)
        for (Resource r : l.held()) ++holders[r];
      out.violations += static_cast<std::size_t>(std::count_if(holders.begin(), holders.end(), [](int h) { return h > 1; }));
    }
  }
  return out;
}

// ---- whole runs ----------------------------------------------------------------------------

// A square grid of n x n nodes `spacing` apart, named n<row><column>.
struct Grid {
  int n = 3;
  double spacing = 4;
  std::string name(int k) const { return "n" + std::to_string(k / n) + std::to_string(k % n); }
  double x(int k) const { return spacing * (k % n); }
  double y(int k) const { return spacing * (k / n); }
  std::string yaml() const {
    std::string nodes, arcs;
    for (int k = 0; k < n * n; ++k) {
      nodes += (k ? ", " : "") + name(k) + ": [" + Value::format_number(x(k)) + ", " + Value::format_number(y(k)) + "]";
      if (k % n + 1 < n) arcs += (arcs.empty() ? "[" : ", [") + name(k) + ", " + name(k + 1) + "]";
      if (k / n + 1 < n) arcs += (arcs.empty() ? "[" : ", [") + name(k) + ", " + name(k + n) + "]";
    }
    return "  MAP:\n    radius: 0.5\n    nodes: {" + nodes + "}\n    arcs: [" + arcs + "]\n";
  }
};

struct Scenario {
  unsigned seed = 1;
  Grid grid;
  int robots = 4;
  double drop = 0;
  std::optional<double> range;  // none: infinite
  std::string protocol = "locks";
  std::string more_channels;  // after range and drop
  double duration = 40;
};

// The world plugin that counts conflicts, appended to a WORLD.
const std::string traffic_map = "  WORLD_PLUGINS:\n  - plugin: traffic_map\n";

// Robots on distinct random nodes, each looping over three random goals, from the seed.
std::string world_yaml(const Scenario& s) {
  std::mt19937_64 random(s.seed);
  const int nodes = s.grid.n * s.grid.n;
  std::vector<int> order(static_cast<std::size_t>(nodes));
  for (int k = 0; k < nodes; ++k) order[static_cast<std::size_t>(k)] = k;
  for (int k = nodes - 1; k > 0; --k) std::swap(order[static_cast<std::size_t>(k)], order[random() % static_cast<std::uint64_t>(k + 1)]);
  std::string agents;
  for (int r = 0; r < s.robots; ++r) {
    const int start = order[static_cast<std::size_t>(r)];
    std::vector<int> goals;
    while (goals.size() < 3) {
      const int g = static_cast<int>(random() % static_cast<std::uint64_t>(nodes));
      // No goal may follow itself, the first not the start, the first not the last (loop).
      const bool repeated = goals.empty() ? g == start : g == goals.back() || (goals.size() == 2 && g == goals.front());
      if (!repeated) goals.push_back(g);
    }
    agents += "  - agent: r" + std::to_string(r) + "\n    BEHAVIOR: unicycle\n    CONTROLLER: traffic_control\n";
    if (s.range) agents += "    COMMUNICATION_AREA: circle(" + Value::format_number(*s.range) + ")\n";
    agents += "    INITIAL: {x: " + Value::format_number(s.grid.x(start)) + ", y: " + Value::format_number(s.grid.y(start)) +
              ", theta: " + Value::format_number(std::numbers::pi / 2 * static_cast<double>(random() % 4)) + "}\n";
    agents += "    start: " + s.grid.name(start) + "\n    goals: [" + s.grid.name(goals[0]) + ", " + s.grid.name(goals[1]) + ", " +
              s.grid.name(goals[2]) + "]\n    loop: true\n    protocol: " + s.protocol + "\n";
  }
  return R"(WORLD:
  TIME_STEP: 0.05
  CONTROL_PERIOD: 0.1
  SEED: )" + std::to_string(s.seed) +
         "\n" + s.grid.yaml() + R"(  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
)" + agents + "  COMMUNICATION:\n  - plugin: range\n  - plugin: drop\n    probability: " +
         Value::format_number(s.drop) + "\n" + s.more_channels + traffic_map;
}

// The map as the test reads it from the config, independently of the law and the plugin.
struct Geometry {
  std::vector<std::array<double, 2>> nodes;
  std::vector<std::array<std::size_t, 2>> arcs;
  double radius = 0, half_lane = 0;

  // `lane`: traffic_map's parameter, 0.6 * radius by default.
  Geometry(const WorldConfig& world, std::optional<double> lane) {
    const Value& map = *world.world.find("MAP");
    std::vector<std::string> names;
    for (const Value::Entry& e : map.at("nodes").as_map()) {
      names.push_back(e.key);
      nodes.push_back(e.value.as<std::array<double, 2>>());
    }
    const auto index = [&](const Value& v) {
      return static_cast<std::size_t>(std::find(names.begin(), names.end(), v.as_string()) - names.begin());
    };
    for (const Value& arc : map.at("arcs").as_list()) arcs.push_back({index(arc.as_list()[0]), index(arc.as_list()[1])});
    radius = map.find("radius") ? map.at("radius").as_number() : 0.5;
    half_lane = lane.value_or(0.6 * radius);
  }

  // The resource a robot at (x, y) occupies: a node within the radius, else the nearest arc
  // within a lane's half width of it, numbered after the nodes; none off the map. Every node
  // and every arc is tried.
  std::optional<std::size_t> occupied(double x, double y) const {
    for (std::size_t k = 0; k < nodes.size(); ++k)
      if (std::hypot(x - nodes[k][0], y - nodes[k][1]) < radius) return k;
    std::optional<std::size_t> nearest;
    double best = half_lane;
    for (std::size_t k = 0; k < arcs.size(); ++k) {
      const auto &a = nodes[arcs[k][0]], &b = nodes[arcs[k][1]];
      const double dx = b[0] - a[0], dy = b[1] - a[1];
      const double along = std::clamp(((x - a[0]) * dx + (y - a[1]) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
      const double d = std::hypot(x - a[0] - along * dx, y - a[1] - along * dy);
      if (d < best) {
        best = d;
        nearest = nodes.size() + k;
      }
    }
    return nearest;
  }
};

// The test's own count of what traffic_map reports, by brute force: sampled at the same
// instants (the states a control step starts from), every robot against every resource, every
// pair of robots against every other, a contact (resource, pair) looked up in the last sample's.
// Every robot of these worlds has states x and y, first.
struct Referee {
  Geometry map;
  std::size_t conflicts = 0, pair_samples = 0, off_map_samples = 0, nodes_visited = 0;
  std::vector<std::array<std::size_t, 3>> contacts;  // (resource, a, b) at the last sample
  std::vector<std::optional<std::size_t>> last_node;
  bool sampled = false;

  Referee(const WorldConfig& world, std::optional<double> lane) : map(world, lane), last_node(world.agents.size()) {}

  void sample(const StateDatabase& db) {
    std::vector<std::optional<std::size_t>> on(db.size());
    for (std::size_t a = 0; a < db.size(); ++a) {
      on[a] = map.occupied(db.state(a)[0], db.state(a)[1]);
      if (!on[a]) ++off_map_samples;
      if (on[a] && *on[a] < map.nodes.size()) {
        if (sampled && last_node[a] != on[a]) ++nodes_visited;
        last_node[a] = on[a];
      }
    }
    sampled = true;
    std::vector<std::array<std::size_t, 3>> now;
    for (std::size_t b = 0; b < db.size(); ++b)
      for (std::size_t a = 0; a < b; ++a)
        if (on[a] && on[a] == on[b]) now.push_back({*on[a], a, b});
    for (const auto& c : now)
      if (std::find(contacts.begin(), contacts.end(), c) == contacts.end()) ++conflicts;
    pair_samples += now.size();
    contacts = now;
  }
};

struct Outcome {
  // From the traffic_map world plugin's metrics.
  double conflicts = 0, conflict_time = 0, off_map = 0, nodes_visited = 0;
  double closest = std::numeric_limits<double>::infinity();  // the server's ground truth
  double goals = 0, deadlocks = 0;                            // the law's metrics, summed
  std::vector<double> final_states;
  std::optional<Referee> referee;  // when asked for
};

// Whether the test counts too, and with which lane (the plugin's default when none).
struct Check {
  bool referee = false;
  std::optional<double> lane;
};

double metric(const Metrics& metrics, const std::string& name) {
  for (const auto& [n, v] : metrics.values())
    if (n == name) return v;
  ADD_FAILURE() << "no metric " << name;
  return 0;
}

double law_metric(const Engine& engine, std::size_t agent, const std::string& name) {
  const Metrics* m = engine.metrics(agent);
  return m ? metric(*m, name) : 0;
}

const WorldPluginHost& traffic_map_plugin(const Engine& engine) {
  for (const auto& w : engine.world_plugins())
    if (w->label() == "traffic_map") return *w;
  throw std::runtime_error("the world has no traffic_map in WORLD_PLUGINS");
}

// Runs `duration` seconds; with a referee, the test counts conflicts too.
Outcome run(const WorldConfig& world, double duration, Check check = {}) {
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  Engine engine(world, plugins, 1);  // first: it refuses a bad map
  const StateDatabase& db = engine.database();
  Outcome out;
  if (check.referee) out.referee.emplace(world, check.lane);
  while (db.time() < duration - 1e-9) {
    if (out.referee && db.step() % world.control_every == 0) out.referee->sample(db);
    engine.step();
  }
  const Metrics& m = traffic_map_plugin(engine).metrics();
  out.conflicts = metric(m, "conflicts");
  out.conflict_time = metric(m, "conflict_time");
  out.off_map = metric(m, "off_map");
  out.nodes_visited = metric(m, "nodes_visited");
  out.closest = engine.ground_truth().min_distance;
  for (std::size_t a = 0; a < db.size(); ++a) {
    out.goals += law_metric(engine, a, "goals_reached");
    out.deadlocks += law_metric(engine, a, "deadlocks");
    out.final_states.insert(out.final_states.end(), db.state(a).begin(), db.state(a).end());
  }
  return out;
}

Outcome run(const Scenario& s, Check check = {}) { return run(parse_world(world_yaml(s), "traffic.yaml", {}), s.duration, check); }

// The plugin's metrics are what the test counted itself.
void expect_referee_agrees(const Outcome& o, double control_period) {
  ASSERT_TRUE(o.referee);
  const Referee& r = *o.referee;
  EXPECT_EQ(o.conflicts, static_cast<double>(r.conflicts));
  EXPECT_NEAR(o.conflict_time, static_cast<double>(r.pair_samples) * control_period, 1e-9);
  EXPECT_NEAR(o.off_map, static_cast<double>(r.off_map_samples) * control_period, 1e-9);
  EXPECT_EQ(o.nodes_visited, static_cast<double>(r.nodes_visited));
}

// The message of the error a config makes the run stop with ("" if it runs `seconds`).
std::string failure(const std::string& yaml, double seconds = 2) {
  try {
    run(parse_world(yaml, "traffic.yaml", {}), seconds);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

constexpr double safety_distance = 0.5;

}  // namespace

TEST(TrafficLocks, NoResourceEverHasTwoHoldersWhateverTheNetworkDoes) {
  std::size_t acquisitions = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const FuzzOutcome f = fuzz(seed, 4, 6, 3000);
    EXPECT_EQ(f.violations, 0u) << "seed " << seed;
    acquisitions += f.acquisitions;
  }
  EXPECT_GT(acquisitions, 2000u) << "and requests are granted";
}

TEST(TrafficLocks, OlderAndRepeatedClaimsAreIgnoredButMoveTheClock) {
  ResourceLocks me(0, 2, {0});
  ResourceLocks other(1, 2, {1});
  const Claims first = other.issue();
  other.release(1);
  const Claims second = other.issue();
  EXPECT_TRUE(me.hear(second));
  EXPECT_FALSE(me.hear(first)) << "older";
  EXPECT_FALSE(me.hear(second)) << "repeated";
  EXPECT_TRUE(me.known()[1]->held.empty());
  me.request({1});
  EXPECT_FALSE(me.try_acquire()) << "the other has not seen the request yet";
  other.hear(me.issue());
  EXPECT_TRUE(me.hear(other.issue()));
  EXPECT_TRUE(me.try_acquire());
  EXPECT_TRUE(me.holds(1));
}

TEST(TrafficLocks, TheYoungestRequestOfACycleOfWaitsGivesWay) {
  // Face to face: each holds the node the other asks for.
  ResourceLocks a(0, 2, {10}), b(1, 2, {11});
  a.request({11, 20});
  b.hear(a.issue());
  b.request({10, 20});  // later, so younger
  a.hear(b.issue());
  b.hear(a.issue());
  EXPECT_FALSE(a.should_give_way());
  EXPECT_TRUE(b.should_give_way());
  b.withdraw();
  a.hear(b.issue());
  EXPECT_FALSE(a.should_give_way()) << "no cycle left";
}

namespace {

// n0 (0, 0) - n1 (4, 0) - n2 (8, 0), radius 0.5, so lanes 0.3 m wide each side. p drives along
// the row at 1 m/s from x = 0.05, u beside it 0.1 m to its right; q is parked on arc n0-n1, r on
// n2, s off the map. No control law: the dynamics alone move them.
const std::string row = "{radius: 0.5, nodes: {n0: [0, 0], n1: [4, 0], n2: [8, 0]}, arcs: [[n0, n1], [n1, n2]]}";

std::string row_of_three(const std::string& plugin_parameters, const std::string& map = row) {
  return R"(WORLD:
  TIME_STEP: 0.05
  CONTROL_PERIOD: 0.1
  MAP: )" + map + R"(
  BEHAVIORS:
  - {name: driving, states: [x, y], control_commands: [], DYNAMIC_MAP: {x: '1', y: '0'}}
  - {name: parked, states: [x, y], control_commands: [], DYNAMIC_MAP: {x: '0', y: '0'}}
  AGENTS:
  - {agent: p, BEHAVIOR: driving, INITIAL: {x: 0.05, y: 0}}
  - {agent: q, BEHAVIOR: parked, INITIAL: {x: 2, y: 0.2}}
  - {agent: r, BEHAVIOR: parked, INITIAL: {x: 8, y: 0}}
  - {agent: s, BEHAVIOR: parked, INITIAL: {x: 2, y: 2}}
  - {agent: u, BEHAVIOR: driving, INITIAL: {x: 0.05, y: -0.1}}
  WORLD_PLUGINS:
  - plugin: traffic_map
)" + plugin_parameters;
}

}  // namespace

TEST(TrafficMap, CountsConflictsOncePerContactAndTimeInConflictAsComputedByHand) {
  // At control step k (t = 0.1 k) p and u are at x = 0.05 + 0.1 k: on n0 for k = 0..4, on arc
  // n0-n1 for 5..34, on n1 for 35..44, on arc n1-n2 for 45..74, on n2 for 75..84, and off the
  // map (0.55 m past n2) for 85..99. Contacts, each counted once however long it lasts:
  //   n0 (p, u); n0-n1 (p, q) (p, u) (q, u); n1 (p, u); n1-n2 (p, u); n2 (p, r) (p, u) (r, u)
  // = 9 conflicts, and 5 + 30 * 3 + 10 + 30 + 10 * 3 = 165 pair-samples = 16.5 s in conflict.
  // Off the map: p and u 15 samples each, s all 100: 13 s. Nodes visited: n1 and n2 by p and u.
  const Outcome o = run(parse_world(row_of_three(""), "row.yaml", {}), 10, {.referee = true, .lane = std::nullopt});
  EXPECT_EQ(o.conflicts, 9);
  EXPECT_NEAR(o.conflict_time, 16.5, 1e-9);
  EXPECT_NEAR(o.off_map, 13, 1e-9);
  EXPECT_EQ(o.nodes_visited, 4);
  expect_referee_agrees(o, 0.1);
  EXPECT_EQ(o.referee->conflicts, 9u);

  // Watching p and u only: one contact per resource they share, 5; 3 s off the map.
  const Outcome pu = run(parse_world(row_of_three("    agents: [p, u]\n"), "row.yaml", {}), 10);
  EXPECT_EQ(pu.conflicts, 5);
  EXPECT_NEAR(pu.conflict_time, 0.5 + 3 + 1 + 3 + 1, 1e-9);
  EXPECT_NEAR(pu.off_map, 3, 1e-9);
  EXPECT_EQ(pu.nodes_visited, 4);
}

TEST(TrafficMap, AgreesWithBruteForceOnAnIrregularMapWithWideLanes) {
  // Diagonal arcs at all angles, lanes as wide as they may be, the node radius (so that near
  // every node the lanes of its arcs overlap: the nearest arc counts), and 150 robots drifting
  // across it all in four directions.
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> x(-2, 14), y(-4, 8);
  std::string agents;
  for (int k = 0; k < 150; ++k)
    agents += "  - {agent: a" + std::to_string(k) + ", BEHAVIOR: d" + std::to_string(k % 4) +
              ", INITIAL: {x: " + Value::format_number(x(random)) + ", y: " + Value::format_number(y(random)) + "}}\n";
  const std::string yaml = R"(WORLD:
  TIME_STEP: 0.1
  MAP:
    nodes: {a: [0, 0], b: [5, 1], c: [9, -2], d: [3, 6], e: [8, 5], f: [12, 3]}
    arcs: [[a, b], [b, c], [a, d], [b, d], [b, e], [c, f], [e, f], [d, e], [c, e]]
  BEHAVIORS:
  - {name: d0, states: [x, y], control_commands: [], DYNAMIC_MAP: {x: '0.3', y: '0.1'}}
  - {name: d1, states: [x, y], control_commands: [], DYNAMIC_MAP: {x: '-0.2', y: '0.25'}}
  - {name: d2, states: [x, y], control_commands: [], DYNAMIC_MAP: {x: '0.05', y: '-0.3'}}
  - {name: d3, states: [x, y], control_commands: [], DYNAMIC_MAP: {x: '-0.25', y: '-0.15'}}
  AGENTS:
)" + agents + "  WORLD_PLUGINS:\n  - plugin: traffic_map\n    lane: 0.5\n";
  const Outcome o = run(parse_world(yaml, "irregular.yaml", {}), 20, {.referee = true, .lane = 0.5});
  expect_referee_agrees(o, 0.1);
  std::cout << "150 robots drifting over an irregular map: " << o.conflicts << " conflicts, " << o.nodes_visited << " nodes visited, "
            << o.off_map << " robot-s off the map\n";
  EXPECT_GT(o.conflicts, 100);
  EXPECT_GT(o.nodes_visited, 10);
  EXPECT_GT(o.off_map, 100);
}

TEST(TrafficMap, DrawsTheMapAndColoursWhatIsOccupiedConflictsInRed) {
  const WorldConfig world = parse_world(row_of_three(""), "row.yaml", {});
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  Engine engine(world, plugins, 1);
  for (int k = 0; k <= 20; ++k) engine.step();  // the update of step 20: p and u at x = 1.05, with q on n0-n1
  const Drawings* drawings = engine.drawings(world.agents.size());
  ASSERT_NE(drawings, nullptr);
  ASSERT_EQ(drawings->layers().size(), 2u);
  const Drawing& map = drawings->layers()[0];
  EXPECT_EQ(map.name(), "traffic map");
  EXPECT_EQ(map.shapes().size(), 2u + 3 + 3) << "two arcs, three node discs and their names";
  const Drawing& occupancy = drawings->layers()[1];
  EXPECT_EQ(occupancy.name(), "occupancy");
  // By resource, nodes first: n2 under r alone (r's colour, the third of the palette
  // traffic_control draws claims with), then n0-n1 in conflict, red, with the robots' names.
  ASSERT_EQ(occupancy.shapes().size(), 3u);
  const Shape& n2 = occupancy.shapes()[0];
  EXPECT_EQ(n2.kind, Shape::Kind::circle);
  EXPECT_EQ(n2.points.at(0), (Point{8, 0}));
  EXPECT_EQ(n2.color, (Color{44, 160, 44, 110}));
  const Shape& arc = occupancy.shapes()[1];
  EXPECT_EQ(arc.kind, Shape::Kind::polyline);
  EXPECT_EQ(arc.color, (Color{255, 0, 0, 160}));
  EXPECT_EQ(arc.size, 10);
  EXPECT_EQ(occupancy.shapes()[2].text, "p, q, u");
  const std::uint64_t revision = occupancy.revision();
  engine.step();
  engine.step();
  EXPECT_EQ(occupancy.revision(), revision) << "redrawn only when what is occupied changes";
}

TEST(TrafficMap, BadMapsAndParametersAreRefusedAtTheirPlace) {
  const auto expect_failure = [](const std::string& yaml, const std::string& expected) {
    const std::string message = failure(yaml);
    EXPECT_EQ(message, expected);
  };
  EXPECT_EQ(failure(row_of_three("    lane: 0.2\n    agents: [p, q]\n")), "") << "the good one runs";
  expect_failure(row_of_three("", "{nodes: {n0: [0, 0], n1: [4, 0]}, arcs: [[n0, x]]}"),
                 "world plugin 'traffic_map', step 0: failed in init: traffic.yaml:4:54: MAP arcs: unknown node 'x' (MAP nodes: n0, n1)");
  expect_failure(row_of_three("", "{nodes: {n0: [0, 0], n1: [4, 4], n2: [4, 0], n3: [0, 4]}, arcs: [[n0, n1], [n2, n3]]}"),
                 "world plugin 'traffic_map', step 0: failed in init: traffic.yaml:4:83: MAP arcs: arc n2-n3 crosses arc n0-n1: robots on "
                 "both would meet where they cross; put a node there");
  std::string no_map = row_of_three("");
  no_map.erase(no_map.find("  MAP"), no_map.find("  BEHAVIORS") - no_map.find("  MAP"));
  EXPECT_EQ(failure(no_map).rfind("world plugin 'traffic_map', step 0: failed in init: traffic_map needs the world variable MAP", 0), 0u)
      << failure(no_map);
  expect_failure(row_of_three("    lanes: 0.2\n"),
                 "world plugin 'traffic_map', step 0: failed in init: traffic.yaml:16:12: traffic_map: unknown parameter 'lanes' (expected "
                 "lane and agents)");
  expect_failure(row_of_three("    lane: 0\n"),
                 "world plugin 'traffic_map', step 0: failed in init: traffic.yaml:16:11: lane must be between 1e-09 and 1e+06, got 0");
  expect_failure(row_of_three("    lane: 0.6\n"),
                 "world plugin 'traffic_map', step 0: failed in init: traffic.yaml:16:11: lane must be at most the MAP radius (0.5 m), "
                 "got 0.6: wider lanes would overlap beyond the node discs");
  expect_failure(row_of_three("    agents: p\n"),
                 "world plugin 'traffic_map', step 0: failed in init: traffic.yaml:16:13: expected a list");
  expect_failure(row_of_three("    agents: [p, z]\n"),
                 "world plugin 'traffic_map', step 0: failed in init: traffic.yaml:16:17: agents: no agent 'z' in the world");
  // q, r and s with states x and w: not robots on the map, unless named.
  const auto without_y = [](std::string yaml) {
    for (const std::string& from : {std::string("states: [x, y], control_commands: [], DYNAMIC_MAP: {x: '0', y: '0'}"),
                                    std::string("y: 0.2}"), std::string("y: 0}}\n  - {agent: s"), std::string("y: 2}")}) {
      std::string to = from;
      to.replace(to.find('y'), 1, "w");
      if (to.find("y: '0'") != std::string::npos) to.replace(to.find("y: '0'"), 1, "w");
      yaml.replace(yaml.find(from), from.size(), to);
    }
    return yaml;
  };
  const Outcome pu = run(parse_world(without_y(row_of_three("")), "row.yaml", {}), 10);
  EXPECT_EQ(pu.conflicts, 5) << "p and u only";
  expect_failure(without_y(row_of_three("    agents: [p, q]\n")),
                 "world plugin 'traffic_map', step 0: failed in update: traffic.yaml:16:17: agents: agent 'q' has no states x and y");
  expect_failure(row_of_three("    agents: [p, p]\n"),
                 "world plugin 'traffic_map', step 0: failed in init: traffic.yaml:16:17: agents: 'p' is listed twice");
}

TEST(TrafficControl, WithoutTheLocksRobotsCollideAndTheCounterSeesIt) {
  Scenario s;
  s.protocol = "none";
  double conflicts = 0, conflict_time = 0;
  std::size_t counted = 0;
  double closest = 1e9;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    s.seed = seed;
    const Outcome o = run(s, {.referee = true, .lane = std::nullopt});
    SCOPED_TRACE("seed " + std::to_string(seed));
    expect_referee_agrees(o, 0.1);
    conflicts += o.conflicts;
    conflict_time += o.conflict_time;
    counted += o.referee->conflicts;
    closest = std::min(closest, o.closest);
  }
  std::cout << "without the locks, 3 seeds: traffic_map.conflicts " << conflicts << " (the test's own count: " << counted
            << "), conflict_time " << conflict_time << " s, closest " << closest << " m\n";
  EXPECT_GT(conflicts, 0);
  EXPECT_GT(counted, 0u);
  EXPECT_LT(closest, safety_distance);
}

// Every seed, loss and range of the matrix on one grid: no conflict ever, robots on their
// lanes, never closer than the safety distance; the goals reached, per cell, are printed.
void expect_safe_everywhere(Grid grid, int robots, unsigned seeds, double duration) {
  const std::vector<std::optional<double>> ranges = {5.0, 8.0, std::nullopt};
  const std::vector<double> drops = {0, 0.2, 0.5};
  std::cout << "goals reached per run, mean over " << seeds << " seeds, " << robots << " robots on a " << grid.n << " x " << grid.n
            << " grid for " << duration << " s (goals / deadlocks):\n  range \\ drop";
  for (double d : drops) std::cout << "\t" << d;
  std::cout << "\n";
  double closest = std::numeric_limits<double>::infinity();
  for (const std::optional<double>& range : ranges) {
    std::cout << "  " << (range ? Value::format_number(*range) + " m" : std::string("infinite"));
    for (double drop : drops) {
      double goals = 0, deadlocks = 0;
      for (unsigned seed = 1; seed <= seeds; ++seed) {
        Scenario s;
        s.seed = seed;
        s.grid = grid;
        s.robots = robots;
        s.drop = drop;
        s.range = range;
        s.duration = duration;
        const Outcome o = run(s);
        const std::string where = "seed " + std::to_string(seed) + ", drop " + Value::format_number(drop) + ", range " +
                                  (range ? Value::format_number(*range) : "infinite");
        EXPECT_EQ(o.conflicts, 0) << where;
        EXPECT_EQ(o.off_map, 0) << where;
        EXPECT_GT(o.closest, safety_distance) << where;
        if (!range && drop == 0) {
          EXPECT_GT(o.goals, 0) << where << ": with ideal communication robots get somewhere";
        }
        goals += o.goals;
        deadlocks += o.deadlocks;
        closest = std::min(closest, o.closest);
      }
      std::cout << "\t" << goals / seeds << " / " << deadlocks / seeds;
    }
    std::cout << "\n";
  }
  std::cout << "  closest two robots ever came: " << closest << " m\n";
}

TEST(TrafficControl, NoConflictOnASmallGridOverSeedsLossesAndRanges) { expect_safe_everywhere(Grid{3, 4}, 4, 20, 40); }

TEST(TrafficControl, NoConflictOnALargerGridOverSeedsLossesAndRanges) { expect_safe_everywhere(Grid{4, 4}, 6, 10, 60); }

TEST(TrafficControl, NoConflictWhenMessagesAreDelayedAndReordered) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    Scenario s;
    s.seed = seed;
    s.drop = 0.2;
    s.grid.n = 4;
    s.robots = 6;
    s.more_channels = "  - plugin: delay\n    mean: 0.3\n    jitter: 0.3\n";  // 0 to 0.6 s: claims overtake each other
    const Outcome o = run(s);
    EXPECT_EQ(o.conflicts, 0) << "seed " << seed;
    EXPECT_GT(o.closest, safety_distance) << "seed " << seed;
    EXPECT_GT(o.goals, 0) << "seed " << seed;
  }
}

TEST(TrafficControl, ASwapOnALaneDeadlocksAndIsReportedNotHidden) {
  // n0 - n1 - n2 in a row: r0 must get to n2 and r1 to n0, through each other.
  const std::string yaml = R"(WORLD:
  TIME_STEP: 0.05
  CONTROL_PERIOD: 0.1
  MAP: {radius: 0.5, nodes: {n0: [0, 0], n1: [4, 0], n2: [8, 0]}, arcs: [[n0, n1], [n1, n2]]}
  BEHAVIORS:
  - {name: unicycle, states: [x, y, theta], control_commands: [v, w], DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}}
  AGENTS:
  - {agent: r0, BEHAVIOR: unicycle, CONTROLLER: traffic_control, INITIAL: {x: 0, y: 0, theta: 0}, start: n0, goals: [n2],
     deadlock_after: 10}
  - {agent: r1, BEHAVIOR: unicycle, CONTROLLER: traffic_control, INITIAL: {x: 8, y: 0, theta: 0}, start: n2, goals: [n0],
     deadlock_after: 10}
)" + traffic_map;
  const Outcome o = run(parse_world(yaml, "lane.yaml", {}), 30);
  EXPECT_EQ(o.conflicts, 0);
  EXPECT_EQ(o.goals, 0);
  EXPECT_GE(o.deadlocks, 1);
}

TEST(TrafficControl, TheBundledConfigRunsWithoutConflicts) {
  const Outcome o = run(load_world_file(std::string(ASCARI_TEST_DATA_DIR) + "/../configs/traffic-control.yaml"), 60);
  EXPECT_EQ(o.conflicts, 0);
  EXPECT_EQ(o.off_map, 0);
  EXPECT_GT(o.closest, safety_distance);
  EXPECT_GT(o.goals, 0);
  EXPECT_GE(o.nodes_visited, o.goals) << "a goal reached is a node visited";
}

TEST(TrafficControl, TheBundledConfigReportsTheWorldMetricsAndRunsAlikeInAgentProcesses) {
  const std::string config = std::string(ASCARI_TEST_DATA_DIR) + "/../configs/traffic-control.yaml";
  const std::string stats = test::temp_path("traffic-stats.json");
  const std::string threads = test::temp_path("traffic-threads.csv"), processes = test::temp_path("traffic-processes.csv");
  const test::ProcessResult t = test::run({ASCARI_BIN_DIR "/ascari-server", config, "--stats", stats, "--record", threads});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("\nmetric traffic_map.conflicts: 0\n"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("\nmetric traffic_map.off_map: 0\n"), std::string::npos) << t.out;
  const nlohmann::json j = nlohmann::json::parse(test::read_file(stats));
  EXPECT_EQ(j["metrics"]["traffic_map.conflicts"], 0);
  EXPECT_EQ(j["metrics"]["traffic_map.conflict_time"], 0);
  EXPECT_GT(j["metrics"]["traffic_map.nodes_visited"].get<double>(), 0);
  const test::ProcessResult p =
      test::run({ASCARI_BIN_DIR "/ascari-launch", config, "--quiet", "--record", processes, "--process-agents", "all"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_EQ(test::read_file(threads), test::read_file(processes)) << "every robot in its own process: the same run";
}

TEST(TrafficControl, TheSameSeedGivesTheSameRun) {
  Scenario s;
  s.seed = 7;
  s.drop = 0.3;
  s.duration = 20;
  EXPECT_EQ(run(s).final_states, run(s).final_states);
}

namespace {

std::string two_robots(const std::string& map, const std::string& r0, const std::string& r1) {
  return R"(WORLD:
  TIME_STEP: 0.05
  CONTROL_PERIOD: 0.1
  MAP: )" + map + R"(
  BEHAVIORS:
  - {name: unicycle, states: [x, y, theta], control_commands: [v, w], DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}}
  AGENTS:
  - {agent: r0, BEHAVIOR: unicycle, CONTROLLER: traffic_control, )" + r0 + R"(}
  - {agent: r1, BEHAVIOR: unicycle, CONTROLLER: traffic_control, )" + r1 + "}\n" + traffic_map;
}

const std::string square = "{nodes: {a: [0, 0], b: [4, 0], c: [4, 4], d: [0, 4]}, arcs: [[a, b], [b, c], [c, d]]}";
const std::string at_a = "INITIAL: {x: 0, y: 0, theta: 0}, start: a, goals: [c]";
const std::string at_c = "INITIAL: {x: 4, y: 4, theta: 0}, start: c, goals: [a]";

}  // namespace

TEST(TrafficControl, CountedAgentsNameTheirNodesByIndex) {
  // r_0 from a (index 0) to c (2), r_1 from c to a, on a ring of four.
  std::string yaml = two_robots("{nodes: {a: [0, 0], b: [4, 0], c: [4, 4], d: [0, 4]}, arcs: [[a, b], [b, c], [c, d], [d, a]]}", "", "");
  yaml.erase(yaml.find("  - {agent: r0"));
  yaml += "  - {agent: r, COUNT: 2, BEHAVIOR: unicycle, CONTROLLER: traffic_control, INITIAL: {x: '4*i', y: '4*i', theta: 0},"
          " start: '2*i', goals: ['2 - 2*i'], deadlock_after: 60}\n" + traffic_map;
  const Outcome o = run(parse_world(yaml, "count.yaml", {}), 60);
  EXPECT_EQ(o.conflicts, 0);
  EXPECT_EQ(o.goals, 2);
}

TEST(TrafficControl, BadMapsAndAgentsAreRefusedAtTheirPlace) {
  const auto expect_failure = [](const std::string& yaml, const std::string& expected) {
    const std::string message = failure(yaml);
    EXPECT_NE(message.find(expected), std::string::npos) << "expected: " << expected << "\ngot:      " << message;
  };
  EXPECT_EQ(failure(two_robots(square, at_a, at_c)), "") << "the good one runs";
  expect_failure(two_robots("{nodes: {a: [0, 0], b: [4, 0]}, arcs: [[a, x]]}", at_a, at_c),
                 "init: traffic.yaml:4:51: MAP arcs: unknown node 'x' (MAP nodes: a, b)");
  expect_failure(two_robots("{nodes: {a: [0, 0], b: [0.6, 0]}, arcs: []}", at_a, at_c),
                 "init: traffic.yaml:4:31: MAP nodes: 'b' is 0.6 m from 'a': nodes must be at least 2 * radius (1 m) apart");
  expect_failure(two_robots("{nodes: {a: [0, 0], b: [4, 0], c: [8, 0]}, arcs: [[a, c]]}", at_a, at_c),
                 "init: traffic.yaml:4:58: MAP arcs: arc a-c passes over node 'b': split it into a-b and b-c");
  expect_failure(two_robots("{nodes: {a: [0, 0], b: [4, 4], c: [4, 0], d: [0, 4]}, arcs: [[a, b], [c, d]]}", at_a, at_c),
                 "init: traffic.yaml:4:77: MAP arcs: arc c-d crosses arc a-b");
  expect_failure(two_robots("{nodes: {a: [0, 0], b: [4, 0], c: [4, 4], e: [9, 9]}, arcs: [[a, b], [b, c]]}",
                            "INITIAL: {x: 0, y: 0, theta: 0}, start: a, goals: [c, e]", at_c),
                 "init: traffic.yaml:8:120: goals: node 'e' cannot be reached from start 'a': no MAP arcs join them");
  expect_failure(two_robots(square, "INITIAL: {x: 0, y: 0, theta: 0}, start: q, goals: [c]", at_c),
                 "init: traffic.yaml:8:106: start: unknown node 'q' (MAP nodes: a, b, c, d)");
  expect_failure(two_robots(square, at_a, at_a),
                 "control: traffic.yaml:8:106: start: agents 'r0' and 'r1' both hold node 'a': two robots cannot start on the same node");
  expect_failure(two_robots(square, "INITIAL: {x: 1, y: 0, theta: 0}, start: a, goals: [c]", at_c),
                 "control: traffic.yaml:8:106: start: the robot is at (1, 0), 1 m from its start node 'a' at (0, 0), "
                 "farther than the MAP radius");
  std::string no_map = two_robots(square, at_a, at_c);
  no_map.erase(no_map.find("  MAP"), no_map.find("  BEHAVIORS") - no_map.find("  MAP"));
  expect_failure(no_map, "init: traffic_control needs the world variable MAP");
}

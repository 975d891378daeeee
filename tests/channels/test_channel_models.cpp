// The bundled channel plugins driven directly through the FilterModule interface, with
// hand-made agent states: range against brute force, drop and delay statistics and
// reproducibility, bandwidth throughput and queue bounds, parameter errors.
#include "allocation_counter.hpp"
#include "plugin_loader.hpp"

#include <ascari/filter_module.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace ascari;

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

PluginLoader& loader() {
  static PluginLoader plugins({ASCARI_PLUGIN_DIR});
  return plugins;
}

// A channel stage with parameters given as (key, value) texts; values that read as numbers
// become numbers, as the config loader makes them. Each value is "located" at w.yaml:L:7
// with L its position in the list (from 3), so that errors can be checked for their place.
struct Parameter {
  std::string key;
  std::string value;
};
Parameters parameters(const std::vector<Parameter>& list) {
  Value::Map map;
  int line = 3;
  for (const Parameter& p : list) {
    const std::string where = "w.yaml:" + std::to_string(line++) + ":7";
    char* end = nullptr;
    const double x = std::strtod(p.value.c_str(), &end);
    if (!p.value.empty() && end && *end == '\0') {
      map.push_back({p.key, Value(Value::Scalar{p.value, true, x, {}}, where)});
    } else {
      map.push_back({p.key, Value::text(p.value, where)});
    }
  }
  return Parameters(Value(std::move(map), "w.yaml:2:3"), "channel");
}

PluginObject<FilterModule> stage(const std::string& name, const std::vector<Parameter>& list = {}, std::uint64_t seed = 1,
                                 std::size_t agents = 0) {
  PluginObject<FilterModule> s = loader().create<FilterModule>(name);
  s->init(ChannelSetup{parameters(list), seed, 0.01, agents});
  return s;
}

std::string init_error(const std::string& name, const std::vector<Parameter>& list) {
  try {
    stage(name, list);
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "(no error)";
}

// ---------------------------------------------------------------------------------------
// Worlds of agents as a channel sees them.

// Views point into the vectors' buffers, which a move keeps; a copy would not.
// What the router does with a stage before routing: updateFilter(), then (for a stage that
// says its rows are per sender) updateRows() for the senders in parts, here in three parts by
// two workers in turn, so that each worker's scratch meets several parts.
void update(FilterModule& stage, AgentStates states, FilterTable& table) {
  states.workers = 2;
  stage.updateFilter(states, table);
  if (!stage.rows_per_sender()) return;
  const std::size_t n = states.senders.size(), third = (n + 2) / 3;
  for (std::size_t begin = 0, part = 0; begin < n; begin += third, ++part)
    stage.updateRows(states, states.senders.subspan(begin, std::min(third, n - begin)), static_cast<unsigned>(part % 2), table);
}

struct World {
  static inline const std::vector<std::string> state_names{"x", "y", "theta"};
  std::vector<std::string> names;
  std::vector<std::vector<double>> states;
  std::vector<AgentView> views;
  std::vector<AgentId> everyone;  // every agent sends

  explicit World(std::size_t n) : names(n), states(n, std::vector<double>(3, 0.0)), views(n) {
    for (std::size_t i = 0; i < n; ++i) {
      everyone.push_back(static_cast<AgentId>(i));
      names[i] = "a" + std::to_string(i);
      views[i].name = &names[i];
      views[i].state_names = &state_names;
      views[i].state = states[i];
    }
  }
  World(World&&) = default;
  World(const World&) = delete;
  void place(std::size_t i, double x, double y, double radius) {
    states[i][0] = x;
    states[i][1] = y;
    views[i].x = x;
    views[i].y = y;
    views[i].radius = radius;
  }
  // As the router makes it: the views' positions packed too.
  AgentStates snapshot(std::uint64_t step = 0) const {
    positions.resize(views.size());
    for (std::size_t i = 0; i < views.size(); ++i) positions[i] = {views[i].x, views[i].y};
    return {static_cast<double>(step) * 0.01, step, views, everyone, {}, 1, positions};
  }
  mutable std::vector<Position> positions;
};

bool placed(const AgentView& v) { return std::isfinite(v.x) && std::isfinite(v.y); }

enum class Mode { sender, receiver, both, either };
Mode mode_of(const std::string& area) {
  return area == "sender" ? Mode::sender : area == "receiver" ? Mode::receiver : area == "both" ? Mode::both : Mode::either;
}

// What the range stage must decide, pair by pair, straight from its documentation.
bool in_range(Mode mode, const AgentView& s, const AgentView& r) {
  if (!placed(s) || !placed(r)) return true;
  const double dx = r.x - s.x, dy = r.y - s.y, d2 = dx * dx + dy * dy;
  const bool by_sender = d2 <= s.radius * s.radius, by_receiver = d2 <= r.radius * r.radius;
  switch (mode) {
    case Mode::sender: return by_sender;
    case Mode::receiver: return by_receiver;
    case Mode::both: return by_sender && by_receiver;
    case Mode::either: return by_sender || by_receiver;
  }
  return false;
}

// A random world with the awkward cases: agents on a lattice (distances exactly equal to a
// radius, several agents at one point), radius 0, infinite radii, agents without position.
World random_world(std::uint64_t seed, std::size_t n, double side) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> coordinate(0.0, side), unit(0.0, 1.0);
  const double radii[] = {0.0, 1.0, 2.5, 3.0, 5.0, 10.0, 10.0, 10.0, 17.0, inf};
  World w(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double radius = radii[random() % std::size(radii)];
    const double kind = unit(random);
    if (kind < 0.04) {
      w.place(i, nan, nan, radius);  // no position
    } else if (kind < 0.3) {
      w.place(i, 5.0 * std::floor(coordinate(random) / 5.0), 5.0 * std::floor(coordinate(random) / 5.0), radius);
    } else {
      w.place(i, coordinate(random) - side / 2, coordinate(random), radius);
    }
  }
  return w;
}

// Compares a filled table with the brute force (and with what an earlier stage allowed).
void expect_matches_brute_force(const World& w, const FilterTable& table, const std::string& area,
                                const FilterTable* before = nullptr) {
  const std::size_t n = w.views.size();
  const Mode mode = mode_of(area);
  std::size_t mismatches = 0;
  for (AgentId s = 0; s < n; ++s) {
    if (!table.hears_everyone(s)) {
      const auto r = table.receivers(s);
      EXPECT_TRUE(std::is_sorted(r.begin(), r.end()) && std::adjacent_find(r.begin(), r.end()) == r.end())
          << "receivers of " << s << " not sorted and unique";
    }
    for (AgentId r = 0; r < n; ++r) {
      if (r == s) continue;
      const bool expected = in_range(mode, w.views[s], w.views[r]) && (!before || before->allows(s, r));
      if (table.allows(s, r) != expected && ++mismatches <= 5)
        ADD_FAILURE() << "area " << area << ": " << s << " -> " << r << " expected " << expected << " (sender at "
                      << w.views[s].x << ", " << w.views[s].y << " R " << w.views[s].radius << "; receiver at " << w.views[r].x
                      << ", " << w.views[r].y << " R " << w.views[r].radius << ")";
    }
  }
  EXPECT_EQ(mismatches, 0u);
}

const char* const areas[] = {"sender", "receiver", "both", "either"};

// ---------------------------------------------------------------------------------------
// Descriptions

TEST(Channels, EachBundledChannelDescribesItselfWithItsParameters) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> expected = {
      {"ideal", {}},
      {"range", {"area"}},
      {"drop", {"probability"}},
      {"delay", {"mean", "jitter"}},
      {"bandwidth", {"sender_rate", "receiver_rate", "queue", "overhead"}},
      {"burst_loss", {"p_good_bad", "p_bad_good", "loss_good", "loss_bad"}},
      {"radio",
       {"tx_power", "reference_loss", "reference_distance", "exponent", "shadowing", "noise_floor", "sensitivity", "modulation", "overhead"}},
      {"schedule", {"events"}},
      {"line_of_sight", {"wall_loss"}}};
  for (const auto& [name, keys] : expected) {
    const PluginDescription d = loader().open(name, PluginKind::channel)->description();
    EXPECT_EQ(d.name, name);
    EXPECT_FALSE(d.description.empty());
    std::vector<std::string> names;
    for (const ParameterDescription& p : d.parameters) {
      names.push_back(p.name);
      EXPECT_FALSE(p.default_value.empty()) << name << "." << p.name << " has no default";
      EXPECT_FALSE(p.help.empty());
    }
    EXPECT_EQ(names, keys) << name;
  }
  const PluginDescription drop = loader().open("drop", PluginKind::channel)->description();
  EXPECT_EQ(drop.parameters[0].default_value, "0.1");
  const PluginDescription range = loader().open("range", PluginKind::channel)->description();
  EXPECT_EQ(range.parameters[0].default_value, "sender");
}

// The router's tables, one per stage, each starting from the previous one without a copy: a
// row reads through until a stage restricts it, and restricting it leaves the earlier table as
// it was.
TEST(Channels, AFilterTableStartedFromAnotherReadsItsRowsUntilItRestrictsThem) {
  FilterTable first, second, third;
  first.reset(6);
  first.restrict_to(0, std::vector<AgentId>{1, 2, 3, 4});
  first.restrict_to(1, std::vector<AgentId>{0, 2});
  second.start_from(first);
  second.restrict_to(0, std::vector<AgentId>{2, 3, 5});  // intersected with first's row
  second.keep_if(1, [](AgentId a) { return a != 0; });
  second.keep_if(2, [](AgentId) { return false; });  // reaches everyone: nothing to keep from
  second.restrict_to(3, std::vector<AgentId>{4});
  third.start_from(second);
  third.restrict_to(3, std::vector<AgentId>{1, 4});
  using L = std::vector<AgentId>;
  const auto row = [](const FilterTable& t, AgentId s) { return L(t.receivers(s).begin(), t.receivers(s).end()); };
  EXPECT_EQ(row(first, 0), (L{1, 2, 3, 4})) << "the earlier table is left as it was";
  EXPECT_EQ(row(first, 1), (L{0, 2}));
  EXPECT_TRUE(first.hears_everyone(3));
  EXPECT_EQ(row(third, 0), (L{2, 3}));
  EXPECT_EQ(row(third, 1), (L{2}));
  EXPECT_TRUE(third.hears_everyone(2));
  EXPECT_EQ(row(third, 3), (L{4}));
  EXPECT_TRUE(third.allows(4, 5) && third.allows(0, 3) && !third.allows(0, 1) && !third.allows(3, 1));
  EXPECT_EQ(third.size(), 6u);
  // A copy by assign() reads nothing from the tables it came from.
  FilterTable copy;
  copy.assign(third);
  first.reset(6);
  second.start_from(first);
  third.start_from(second);
  EXPECT_TRUE(third.hears_everyone(0) && third.hears_everyone(3));
  EXPECT_EQ(row(copy, 0), (L{2, 3}));
  EXPECT_EQ(row(copy, 1), (L{2}));
  EXPECT_EQ(row(copy, 3), (L{4}));
  EXPECT_TRUE(copy.hears_everyone(2) && copy.hears_everyone(5));
}

TEST(Channels, IdealLetsEverythingThrough) {
  World w(5);
  for (std::size_t i = 0; i < 5; ++i) w.place(i, 100.0 * static_cast<double>(i), 0, 1);
  auto ideal = stage("ideal");
  FilterTable table;
  table.reset(5);
  update(*ideal, w.snapshot(), table);
  for (AgentId s = 0; s < 5; ++s) EXPECT_TRUE(table.hears_everyone(s));
  const std::vector<std::uint8_t> bytes(10, 1);
  const MessageInfo m{0, 0, true, "t", "T", bytes, 0.0, 0};
  Verdict v;
  ideal->receive(m, v);
  ideal->forward(m, 3, v);
  EXPECT_FALSE(v.dropped());
  EXPECT_EQ(v.delay(), 0.0);
}

// The signal along the chain: attenuations add up, an RSSI is whatever the last stage set,
// and reset() starts a receiver from what the stages before left it.
TEST(Channels, AVerdictCarriesTheAttenuationAndTheRssiAlongTheChain) {
  Verdict v;
  EXPECT_EQ(v.attenuation(), 0.0);
  EXPECT_TRUE(std::isnan(v.rssi()));
  v.attenuate(10);
  v.attenuate(2.5);
  EXPECT_EQ(v.attenuation(), 12.5);
  v.set_rssi(-71);
  v.set_rssi(-72);
  EXPECT_EQ(v.rssi(), -72.0);
  EXPECT_FALSE(v.dropped());
  v.reset(0.5, 3, -60);
  EXPECT_EQ(v.delay(), 0.5);
  EXPECT_EQ(v.attenuation(), 3.0);
  EXPECT_EQ(v.rssi(), -60.0);
  v.reset(0);
  EXPECT_EQ(v.attenuation(), 0.0);
  EXPECT_TRUE(std::isnan(v.rssi()));
}

// ---------------------------------------------------------------------------------------
// range

TEST(Range, HandComputedCases) {
  // Sender 0 at the origin with R 5; 1 at distance exactly 5 (3-4-5), 2 at 5.000001, 3 with
  // R 20 at distance 10, 4 without position, 5 with infinite radius at distance 100.
  World w(6);
  w.place(0, 0, 0, 5);
  w.place(1, 3, 4, 1);
  w.place(2, 5.000001, 0, 1);
  w.place(3, 0, -10, 20);
  w.place(4, nan, nan, 1);
  w.place(5, 100, 0, inf);
  const auto allowed = [&](const std::string& area) {
    auto range = stage("range", {{"area", area}});
    FilterTable table;
    table.reset(6);
    update(*range, w.snapshot(), table);
    std::vector<std::vector<int>> out(6);
    for (AgentId s = 0; s < 6; ++s)
      for (AgentId r = 0; r < 6; ++r)
        if (r != s && table.allows(s, r)) out[s].push_back(static_cast<int>(r));
    return out;
  };
  using L = std::vector<std::vector<int>>;
  // sender: 0 reaches 1 (boundary) and 4 (unplaced); 3 reaches 0, 1 (d 14.3), 2 (d 11.2) and 4;
  // 4 (unplaced) and 5 (infinite) reach everyone.
  EXPECT_EQ(allowed("sender"), (L{{1, 4}, {4}, {4}, {0, 1, 2, 4}, {0, 1, 2, 3, 5}, {0, 1, 2, 3, 4}}));
  // receiver: r hears s when s is within r's radius; 5 hears everyone placed, 4 is unrestricted.
  EXPECT_EQ(allowed("receiver"), (L{{3, 4, 5}, {0, 3, 4, 5}, {3, 4, 5}, {4, 5}, {0, 1, 2, 3, 5}, {4}}));
  EXPECT_EQ(allowed("both"), (L{{4}, {4}, {4}, {4}, {0, 1, 2, 3, 5}, {4}}));
  EXPECT_EQ(allowed("either"), (L{{1, 3, 4, 5}, {0, 3, 4, 5}, {3, 4, 5}, {0, 1, 2, 4, 5}, {0, 1, 2, 3, 5}, {0, 1, 2, 3, 4}}));
}

TEST(Range, MatchesBruteForceOnRandomWorlds) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    // Sparse, dense, and a thin strip (a degenerate bounding box).
    const std::size_t n = 150 + 40 * seed;
    World w = random_world(seed, n, seed % 2 ? 60.0 : 25.0);
    if (seed == 6)
      for (std::size_t i = 0; i < n; ++i)
        if (placed(w.views[i])) w.place(i, w.views[i].x * 50, 7.0, w.views[i].radius);
    for (const char* area : areas) {
      SCOPED_TRACE(std::string("seed ") + std::to_string(seed) + ", area " + area);
      auto range = stage("range", {{"area", area}}, seed, n);
      FilterTable table;
      table.reset(n);
      update(*range, w.snapshot(), table);
      expect_matches_brute_force(w, table, area);
      // Move everyone a little and update the same instance again.
      std::mt19937_64 random(seed + 100);
      std::normal_distribution<double> step(0.0, 2.0);
      for (std::size_t i = 0; i < n; ++i)
        if (placed(w.views[i])) w.place(i, w.views[i].x + step(random), w.views[i].y + step(random), w.views[i].radius);
      table.reset(n);
      update(*range, w.snapshot(1), table);
      expect_matches_brute_force(w, table, area);
    }
  }
}

// The grid is kept from one update to the next and only the agents that changed cell move in
// it: every kind of change, a few at a time (the incremental path) and many at once (a new
// layout), against the brute force after each update of the same instance.
TEST(Range, FollowsAgentsThatMoveAcrossCellsLoseOrGainTheirPlaceOrLeaveTheBox) {
  const std::size_t n = 300;
  const double side = 60;
  // One finite radius but for a few 0s, so that the cell size stays while agents come and go.
  const double radii[] = {5.0, 5.0, 5.0, 5.0, 0.0, inf};
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> coordinate(0.0, side), unit(0.0, 1.0);
  std::normal_distribution<double> drift(0.0, 0.05), hop(0.0, 8.0);
  World w(n);
  for (std::size_t i = 0; i < n; ++i)
    w.place(i, i % 25 == 0 ? nan : coordinate(random), coordinate(random), radii[random() % std::size(radii)]);
  std::vector<PluginObject<FilterModule>> ranges;
  for (const char* area : areas) ranges.push_back(stage("range", {{"area", area}}, 1, n));
  const auto pick = [&] { return static_cast<std::size_t>(random() % n); };
  for (std::uint64_t step = 0; step < 40; ++step) {
    SCOPED_TRACE("step " + std::to_string(step));
    for (std::size_t i = 0; i < n; ++i)
      if (placed(w.views[i])) w.place(i, w.views[i].x + drift(random), w.views[i].y + drift(random), w.views[i].radius);
    for (int k = 0; k < 3; ++k) {  // into another cell, maybe a row or two away
      const std::size_t i = pick();
      if (placed(w.views[i])) w.place(i, w.views[i].x + hop(random), w.views[i].y + hop(random), w.views[i].radius);
    }
    const std::size_t lost = pick(), found = pick(), away = pick();
    w.place(lost, step % 2 ? nan : w.views[lost].x, step % 2 ? w.views[lost].y : inf, w.views[lost].radius);
    if (!placed(w.views[found])) w.place(found, coordinate(random), coordinate(random), w.views[found].radius);
    if (step % 5 == 0) w.place(away, side * (unit(random) < 0.5 ? -3 : 4), coordinate(random), w.views[away].radius);
    if (step == 20)  // a crowd leaves the box at once, then comes back
      for (std::size_t i = 0; i < n / 3; ++i) w.place(i, w.views[i].x + 2 * side, w.views[i].y - side, w.views[i].radius);
    if (step == 21)
      for (std::size_t i = 0; i < n / 3; ++i) w.place(i, w.views[i].x - 2 * side, w.views[i].y + side, w.views[i].radius);
    for (std::size_t k = 0; k < std::size(areas); ++k) {
      SCOPED_TRACE(areas[k]);
      FilterTable table;
      table.reset(n);
      update(*ranges[k], w.snapshot(step), table);
      expect_matches_brute_force(w, table, areas[k]);
    }
  }
}

TEST(Range, EdgeWorlds) {
  for (const char* area : areas) {
    SCOPED_TRACE(area);
    // Everyone at one point with radius 0; nobody placed; all radii infinite; a single agent.
    World same(20), nowhere(10), unbounded(10), one(1);
    for (std::size_t i = 0; i < 20; ++i) same.place(i, 1.5, -2.5, 0);
    for (std::size_t i = 0; i < 10; ++i) nowhere.place(i, nan, 3, 4);
    for (std::size_t i = 0; i < 10; ++i) unbounded.place(i, static_cast<double>(i) * 1e6, 0, inf);
    one.place(0, 0, 0, 1);
    for (World* w : {&same, &nowhere, &unbounded, &one}) {
      auto range = stage("range", {{"area", area}});
      FilterTable table;
      table.reset(w->views.size());
      update(*range, w->snapshot(), table);
      expect_matches_brute_force(*w, table, area);
    }
  }
}

TEST(Range, OnlyTakesAwayWhatEarlierStagesAllowed) {
  const std::size_t n = 200;
  World w = random_world(42, n, 40);
  std::mt19937_64 random(7);
  for (const char* area : areas) {
    SCOPED_TRACE(area);
    FilterTable before;
    before.reset(n);
    for (AgentId s = 0; s < n; s += 2) {  // every other sender reaches a random half
      std::vector<AgentId> half;
      for (AgentId r = 0; r < n; ++r)
        if (random() % 2) half.push_back(r);
      before.restrict_to(s, half);
    }
    FilterTable table = before;
    auto range = stage("range", {{"area", area}});
    update(*range, w.snapshot(), table);
    expect_matches_brute_force(w, table, area, &before);
  }
}

TEST(Range, TenThousandAgentsUseTheGridNotAllPairs) {
  // The benchmark world: 10,000 agents with circle(10) in 1 km x 1 km.
  const std::size_t n = 10000;
  World a(n), b(n);
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> coordinate(0.0, 1000.0), jiggle(-0.5, 0.5);
  for (std::size_t i = 0; i < n; ++i) {
    a.place(i, coordinate(random), coordinate(random), 10);
    b.place(i, a.views[i].x + jiggle(random), a.views[i].y + jiggle(random), 10);
  }
  for (const char* area : {"sender", "either"}) {
    SCOPED_TRACE(area);
    auto range = stage("range", {{"area", area}}, 1, n);
    FilterTable table;
    using clock = std::chrono::steady_clock;
    // Warm up on both worlds, then time alternating updates and count allocations.
    for (int k = 0; k < 4; ++k) {
      table.reset(n);
      update(*range, (k % 2 ? b : a).snapshot(), table);
    }
    std::vector<double> seconds;
    seconds.reserve(20);
    const std::size_t allocations_before = allocation_count();
    for (int k = 0; k < 20; ++k) {
      table.reset(n);
      const auto t0 = clock::now();
      update(*range, (k % 2 ? b : a).snapshot(), table);
      seconds.push_back(std::chrono::duration<double>(clock::now() - t0).count());
    }
    EXPECT_EQ(allocation_count() - allocations_before, 0u) << "a warm update allocated";
    std::sort(seconds.begin(), seconds.end());
    const double median = seconds[seconds.size() / 2];

    // The yardstick: the same lists from all pairs, as a naive stage would make them.
    const Mode mode = mode_of(area);
    std::vector<std::vector<AgentId>> lists(n);
    const auto t0 = clock::now();
    std::size_t pairs = 0;
    for (AgentId s = 0; s < n; ++s)
      for (AgentId r = 0; r < n; ++r)
        if (in_range(mode, b.views[s], b.views[r])) lists[s].push_back(r);
    const double all_pairs = std::chrono::duration<double>(clock::now() - t0).count();
    // And the result at this size.
    std::size_t mismatches = 0;
    for (AgentId s = 0; s < n; ++s) {
      pairs += lists[s].size() - 1;
      for (AgentId r = 0; r < n; ++r)
        if (r != s) mismatches += table.allows(s, r) != std::binary_search(lists[s].begin(), lists[s].end(), r);
    }
    EXPECT_EQ(mismatches, 0u);
    EXPECT_GT(pairs, n);  // about pi neighbours each
    std::printf("range (%s), 10,000 agents: update %.3f ms (median of 20); all pairs %.1f ms; %zu links\n", area,
                median * 1e3, all_pairs * 1e3, pairs);
    EXPECT_LT(median, all_pairs / 20);
    EXPECT_LT(median, 0.02);  // generous for a loaded 2-core machine; about 0.5 ms unloaded
  }
}

TEST(Range, InitAllocatesInThePlugin) {
  // The allocation counter sees the plugins' allocations (so the zero above means something).
  const std::size_t before = allocation_count();
  auto range = stage("range", {}, 1, 1000);
  EXPECT_GT(allocation_count() - before, 5u);
}

TEST(Range, ParameterErrorsNameTheirPlace) {
  EXPECT_EQ(init_error("range", {{"area", "sendr"}}), "w.yaml:3:7: area must be sender, receiver, both or either, got 'sendr'");
  EXPECT_EQ(init_error("range", {{"area", "sender"}}), "(no error)");
}

// ---------------------------------------------------------------------------------------
// drop

// The drop decisions for `messages` broadcasts from rotating senders to `receivers` agents.
std::vector<bool> drop_decisions(FilterModule& drop, std::size_t messages, AgentId senders, AgentId receivers) {
  std::vector<bool> out;
  out.reserve(messages * receivers);
  const std::vector<std::uint8_t> bytes(8, 0);
  Verdict v;
  for (std::uint64_t id = 0; id < messages; ++id) {
    const AgentId sender = static_cast<AgentId>(id % senders);
    const MessageInfo m{id, sender, true, "t", "T", bytes, 0.01 * static_cast<double>(id), id, id / senders};
    for (AgentId r = 0; r < receivers; ++r) {
      v.reset(0);
      drop.forward(m, r, v);
      out.push_back(v.dropped());
      if (v.dropped()) {
        EXPECT_EQ(v.reason(), "random loss");
      }
    }
  }
  return out;
}

TEST(Drop, RateWithinFourSigmaOfTheProbability) {
  for (double p : {0.1, 0.5, 0.03}) {
    auto drop = stage("drop", {{"probability", Value::format_number(p)}}, 11);
    const std::vector<bool> d = drop_decisions(*drop, 1000, 50, 100);  // 100,000 pairs, 5,000 links
    const double pairs = static_cast<double>(d.size());
    const double dropped = static_cast<double>(std::count(d.begin(), d.end(), true));
    const double sigma = std::sqrt(pairs * p * (1 - p));
    EXPECT_NEAR(dropped, pairs * p, 4 * sigma) << "p = " << p;
  }
  // The default is 0.1.
  auto drop = stage("drop", {}, 11);
  const std::vector<bool> d = drop_decisions(*drop, 1000, 50, 100);
  EXPECT_NEAR(static_cast<double>(std::count(d.begin(), d.end(), true)), 10000.0, 4 * std::sqrt(1e5 * 0.09));
}

TEST(Drop, ZeroAndOneAreExact) {
  auto never = stage("drop", {{"probability", "0"}}, 5);
  auto always = stage("drop", {{"probability", "1"}}, 5);
  const std::vector<bool> n = drop_decisions(*never, 100, 7, 20), a = drop_decisions(*always, 100, 7, 20);
  EXPECT_EQ(std::count(n.begin(), n.end(), true), 0);
  EXPECT_EQ(std::count(a.begin(), a.end(), true), 2000);
}

TEST(Drop, SameSeedSameDecisionsOtherSeedOthers) {
  auto one = stage("drop", {{"probability", "0.3"}}, 1234);
  auto two = stage("drop", {{"probability", "0.3"}}, 1234);
  auto other = stage("drop", {{"probability", "0.3"}}, 1235);
  const std::vector<bool> a = drop_decisions(*one, 200, 10, 50), b = drop_decisions(*two, 200, 10, 50),
                          c = drop_decisions(*other, 200, 10, 50);
  EXPECT_EQ(a, b);
  std::size_t differ = 0;
  for (std::size_t k = 0; k < a.size(); ++k) differ += a[k] != c[k];
  // Independent streams differ on 2 p (1 - p) = 42 % of 10,000 pairs.
  EXPECT_NEAR(static_cast<double>(differ), 4200.0, 4 * std::sqrt(10000 * 0.42 * 0.58));
}

TEST(Drop, ALinksDecisionsDoNotDependOnOtherLinksTraffic) {
  // Link 3 -> 8 alone, and the same link with traffic on other links (its reverse, the same
  // sender to others, others to the same receiver) in between.
  auto alone = stage("drop", {{"probability", "0.5"}}, 99);
  auto busy = stage("drop", {{"probability", "0.5"}}, 99);
  const std::vector<std::uint8_t> bytes(8, 0);
  std::vector<bool> a, b;
  Verdict v;
  std::uint64_t id = 0;
  for (std::uint64_t sequence = 0; sequence < 500; ++sequence) {  // each sender's message number
    const MessageInfo m{id++, 3, false, "t", "T", bytes, 0.0, 0, sequence};
    v.reset(0);
    alone->forward(m, 8, v);
    a.push_back(v.dropped());

    for (AgentId other : {8u, 1u, 2u}) {
      const MessageInfo noise{id++, other, true, "t", "T", bytes, 0.0, 0, sequence};
      for (AgentId r : {3u, 8u, 4u}) {
        v.reset(0);
        busy->forward(noise, r, v);
      }
    }
    const MessageInfo same{id++, 3, false, "t", "T", bytes, 0.0, 0, sequence};
    v.reset(0);
    busy->forward(same, 4, v);  // same sender, another receiver
    v.reset(0);
    busy->forward(same, 8, v);
    b.push_back(v.dropped());
  }
  EXPECT_EQ(a, b);
  EXPECT_GT(std::count(a.begin(), a.end(), true), 150);
  EXPECT_LT(std::count(a.begin(), a.end(), true), 350);
}

TEST(Drop, ParameterErrorsNameTheirPlace) {
  EXPECT_EQ(init_error("drop", {{"probability", "1.5"}}), "w.yaml:3:7: probability must be between 0 and 1, got 1.5");
  EXPECT_EQ(init_error("drop", {{"probability", "-0.1"}}), "w.yaml:3:7: probability must be between 0 and 1, got -0.1");
  EXPECT_EQ(init_error("drop", {{"probability", "often"}}), "w.yaml:3:7: probability: expected a number between 0 and 1, got 'often'");
}

// ---------------------------------------------------------------------------------------
// burst_loss

// The decisions on one link, message after message.
std::vector<bool> link_losses(FilterModule& stage, AgentId sender, AgentId receiver, std::size_t messages, std::string* reason = nullptr) {
  const std::vector<std::uint8_t> bytes(8, 0);
  std::vector<bool> out;
  Verdict v;
  for (std::uint64_t id = 0; id < messages; ++id) {
    v.reset(0);
    stage.forward(MessageInfo{id, sender, true, "t", "T", bytes, 0.0, id, id}, receiver, v);
    out.push_back(v.dropped());
    if (v.dropped() && reason) *reason = v.reason();
  }
  return out;
}

TEST(BurstLoss, LossRateAndBurstLengthAreTheChainsOwn) {
  // Bad a fraction 0.04 / (0.04 + 0.2) = 1/6 of the time; bad spells of 1 / 0.2 = 5 messages.
  auto burst = stage("burst_loss", {{"p_good_bad", "0.04"}, {"p_bad_good", "0.2"}}, 21);
  std::size_t lost = 0, bursts = 0, total = 0;
  for (AgentId r = 1; r <= 20; ++r) {
    const std::vector<bool> d = link_losses(*burst, 0, r, 5000);
    total += d.size();
    for (std::size_t k = 0; k < d.size(); ++k) {
      lost += d[k];
      bursts += d[k] && (k == 0 || !d[k - 1]);
    }
  }
  const double rate = static_cast<double>(lost) / static_cast<double>(total);
  EXPECT_NEAR(rate, 1.0 / 6.0, 0.01);
  EXPECT_NEAR(static_cast<double>(lost) / static_cast<double>(bursts), 5.0, 0.3) << "mean burst length";
  // Independent losses at the same rate would make bursts of 1 / (1 - 1/6) = 1.2 messages.
}

TEST(BurstLoss, TheLossesOfEachStateApply) {
  std::string reason;
  auto never_bad = stage("burst_loss", {{"p_good_bad", "0"}, {"loss_good", "0.25"}}, 3);
  const std::vector<bool> good = link_losses(*never_bad, 2, 5, 20000, &reason);
  EXPECT_NEAR(static_cast<double>(std::count(good.begin(), good.end(), true)), 5000, 4 * std::sqrt(20000 * 0.25 * 0.75));
  EXPECT_EQ(reason, "burst loss (good state)");
  auto always_bad = stage("burst_loss", {{"p_good_bad", "1"}, {"p_bad_good", "0"}, {"loss_bad", "1"}}, 3);
  const std::vector<bool> bad = link_losses(*always_bad, 2, 5, 100, &reason);
  EXPECT_EQ(std::count(bad.begin(), bad.end(), true), 100);
  EXPECT_EQ(reason, "burst loss (bad state)");
}

TEST(BurstLoss, ALinksLossesDependOnlyOnItsOwnMessages) {
  auto alone = stage("burst_loss", {{"p_good_bad", "0.1"}, {"p_bad_good", "0.3"}}, 8);
  auto busy = stage("burst_loss", {{"p_good_bad", "0.1"}, {"p_bad_good", "0.3"}}, 8);
  const std::vector<bool> a = link_losses(*alone, 3, 8, 300);
  std::vector<bool> b;
  const std::vector<std::uint8_t> bytes(8, 0);
  Verdict v;
  for (std::uint64_t id = 0; id < 300; ++id) {
    for (AgentId other : {4u, 9u}) {  // the same sender to others, and the reverse link
      v.reset(0);
      busy->forward(MessageInfo{id, 3, true, "t", "T", bytes, 0.0, id, id}, other, v);
      v.reset(0);
      busy->forward(MessageInfo{id, 8, true, "t", "T", bytes, 0.0, id, id}, 3, v);
    }
    v.reset(0);
    busy->forward(MessageInfo{id, 3, true, "t", "T", bytes, 0.0, id, id}, 8, v);
    b.push_back(v.dropped());
  }
  EXPECT_EQ(a, b);
  auto other_seed = stage("burst_loss", {{"p_good_bad", "0.1"}, {"p_bad_good", "0.3"}}, 9);
  EXPECT_NE(link_losses(*other_seed, 3, 8, 300), a);
}

TEST(BurstLoss, ParameterErrorsNameTheirPlace) {
  EXPECT_EQ(init_error("burst_loss", {{"p_good_bad", "2"}}), "w.yaml:3:7: p_good_bad must be between 0 and 1, got 2");
  EXPECT_EQ(init_error("burst_loss", {{"p_bad_good", "0.1"}, {"loss_bad", "all"}}),
            "w.yaml:4:7: loss_bad: expected a number between 0 and 1, got 'all'");
}

// ---------------------------------------------------------------------------------------
// radio

// The fraction of `messages` messages of `bytes` bytes lost from agent 0 at the origin to
// agent 1 at distance d, after stages that attenuated each by `attenuation` dB, the last
// reason and the last RSSI.
struct RadioOutcome {
  double lost = 0;
  std::string reason;
  double rssi = nan;
};
RadioOutcome radio_losses(FilterModule& radio, double d, std::size_t bytes, int messages = 20000, double attenuation = 0) {
  World w(3);
  w.place(0, 0, 0, inf);
  w.place(1, d, 0, inf);
  w.views[2].x = w.views[2].y = nan;  // no position
  FilterTable table;
  table.reset(3);
  update(radio, w.snapshot(), table);
  EXPECT_TRUE(table.hears_everyone(0)) << "radio decides per message, not in the table";
  const std::vector<std::uint8_t> payload(bytes, 0);
  RadioOutcome out;
  Verdict v;
  int lost = 0;
  for (int k = 0; k < messages; ++k) {
    const MessageInfo m{static_cast<std::uint64_t>(k), 0, true, "t", "T", payload, 0.0, 0, static_cast<std::uint64_t>(k)};
    v.reset(0, attenuation);
    radio.forward(m, 1, v);
    lost += v.dropped();
    if (v.dropped()) out.reason = v.reason();
    out.rssi = v.rssi();
    v.reset(0, attenuation);
    radio.forward(m, 2, v);
    EXPECT_FALSE(v.dropped()) << "an agent with no position is not restricted";
    EXPECT_TRUE(std::isnan(v.rssi())) << "nor given an RSSI";
  }
  out.lost = lost / static_cast<double>(messages);
  return out;
}

// The formula of plugins/channels/radio/radio.cpp, written again.
double expected_per(double d, std::size_t bytes, bool qpsk, double overhead = 16, double attenuation = 0) {
  const double received = 0 - 40 - 27 * std::log10(std::max(d, 1.0)) - attenuation;
  const double snr = std::pow(10.0, (received + 95) / 10);
  const double ber = 0.5 * std::erfc(std::sqrt(qpsk ? snr / 2 : snr));
  return 1 - std::pow(1 - ber, 8 * (static_cast<double>(bytes) + overhead));
}

TEST(Radio, PacketErrorRateFollowsTheLinkBudget) {
  for (const bool qpsk : {false, true})
    for (const double d : {20.0, 50.0, 60.0, 70.0}) {
      auto radio = stage("radio", {{"shadowing", "0"}, {"modulation", qpsk ? "qpsk" : "bpsk"}, {"sensitivity", "-1000"}}, 4);
      const double per = expected_per(d, 20, qpsk);
      const RadioOutcome o = radio_losses(*radio, d, 20);
      EXPECT_NEAR(o.lost, per, 4 * std::sqrt(per * (1 - per) / 20000) + 1e-9) << "d = " << d << (qpsk ? " qpsk" : " bpsk");
      if (o.lost > 0) {
        EXPECT_EQ(o.reason, "packet error");
      }
    }
  // Longer messages fail more often at the same distance.
  auto radio = stage("radio", {{"shadowing", "0"}}, 4);
  EXPECT_GT(radio_losses(*radio, 55, 200).lost, radio_losses(*radio, 55, 10).lost + 0.1);
}

TEST(Radio, SensitivityIsACutOffAndShadowingBlursIt) {
  // Received power is -80 dBm at 10^(40/27) = 30.4 m.
  auto sharp = stage("radio", {{"shadowing", "0"}, {"sensitivity", "-80"}, {"noise_floor", "-200"}}, 2);
  EXPECT_EQ(radio_losses(*sharp, 29, 20, 1000).lost, 0.0);
  const RadioOutcome beyond = radio_losses(*sharp, 32, 20, 1000);
  EXPECT_EQ(beyond.lost, 1.0);
  EXPECT_EQ(beyond.reason, "below sensitivity");
  // With 6 dB of shadowing, at 25 m (-77.7 dBm, 2.3 dB above the cut-off) a message is lost
  // when the shadowing exceeds 2.3 dB: Q(2.3 / 6) = 0.35.
  auto blurred = stage("radio", {{"shadowing", "6"}, {"sensitivity", "-80"}, {"noise_floor", "-200"}}, 2);
  const double margin = -40 - 27 * std::log10(25.0) + 80;
  const double p = 0.5 * std::erfc(margin / 6 / std::sqrt(2.0));
  EXPECT_NEAR(radio_losses(*blurred, 25, 20).lost, p, 4 * std::sqrt(p * (1 - p) / 20000));
}

// What the stages before it attenuated comes off the received power: the RSSI it sets and
// the packet error rate drawn from it.
TEST(Radio, TheAttenuationBeforeItWeakensTheSignalAndTheRssiSaysSo) {
  for (const double attenuation : {0.0, 20.0}) {
    SCOPED_TRACE(attenuation);
    auto radio = stage("radio", {{"shadowing", "0"}, {"sensitivity", "-1000"}}, 4);
    // At 12 m the link is clean (-69.1 dBm, SNR 25.9 dB); 20 dB less leaves an SNR of 5.9 dB
    // and a packet error rate of about a half.
    const double per = expected_per(12, 20, false, 16, attenuation);
    const RadioOutcome o = radio_losses(*radio, 12, 20, 20000, attenuation);
    EXPECT_EQ(o.rssi, 0 - 40 - 10 * 2.7 * std::log10(12.0) - attenuation);
    EXPECT_NEAR(o.lost, per, 4 * std::sqrt(per * (1 - per) / 20000) + 1e-9);
    if (attenuation > 0) {
      EXPECT_GT(per, 0.3);
      EXPECT_LT(per, 0.9);
    } else {
      EXPECT_LT(per, 1e-6);
    }
  }
}

TEST(Radio, ParameterErrorsNameTheirPlace) {
  EXPECT_EQ(init_error("radio", {{"modulation", "fsk"}}), "w.yaml:3:7: modulation must be bpsk or qpsk, got 'fsk'");
  EXPECT_EQ(init_error("radio", {{"shadowing", "-1"}}), "w.yaml:3:7: shadowing must be between 0 and 1000, got -1");
  EXPECT_EQ(init_error("radio", {{"exponent", "steep"}}), "w.yaml:3:7: exponent: expected a number between 0 and 100, got 'steep'");
}

// The changed parameters apply from the next message on; the others and the links' random
// streams stay: after the change, the stage decides as one that had the new parameters from
// the start and the same number of messages before.
TEST(Radio, ChangeTakesTheNewParametersAndKeepsTheStreams) {
  const std::vector<Parameter> before = {{"shadowing", "6"}, {"sensitivity", "-80"}, {"noise_floor", "-95"}};
  const std::vector<Parameter> after = {{"shadowing", "6"}, {"sensitivity", "-90"}, {"noise_floor", "-88"}, {"tx_power", "3"}};
  auto changed = stage("radio", before, 5);
  auto fresh = stage("radio", after, 5);
  radio_losses(*changed, 30, 20, 500);
  radio_losses(*fresh, 30, 20, 500);  // the same draws spent
  changed->change(parameters({{"sensitivity", "-90"}, {"noise_floor", "-88"}, {"tx_power", "3"}}));
  World w(2);
  w.place(0, 0, 0, inf);
  w.place(1, 30, 0, inf);
  FilterTable table;
  table.reset(2);
  update(*changed, w.snapshot(), table);
  update(*fresh, w.snapshot(), table);
  const std::vector<std::uint8_t> payload(20, 0);
  int lost = 0;
  for (int k = 0; k < 2000; ++k) {
    const MessageInfo m{static_cast<std::uint64_t>(k), 0, true, "t", "T", payload, 0.0, 0, static_cast<std::uint64_t>(k)};
    Verdict a, b;
    changed->forward(m, 1, a);
    fresh->forward(m, 1, b);
    ASSERT_EQ(a.dropped(), b.dropped()) << k;
    ASSERT_EQ(a.reason(), b.reason()) << k;
    ASSERT_EQ(a.rssi(), b.rssi()) << k;
    lost += a.dropped();
  }
  EXPECT_GT(lost, 0);
  EXPECT_LT(lost, 2000);
}

TEST(Radio, ABadChangeFailsNamingTheParameterAndChangesNothing) {
  const auto change_error = [](const std::vector<Parameter>& list) {
    auto radio = stage("radio", {{"shadowing", "0"}, {"sensitivity", "-80"}, {"noise_floor", "-200"}}, 2);
    try {
      radio->change(parameters(list));
    } catch (const ParameterError& e) {
      // Nothing was taken, not even the good values before the bad one: at 29 m (-79.5 dBm)
      // nothing is lost, at 32 m everything is.
      EXPECT_EQ(radio_losses(*radio, 29, 20, 100).lost, 0.0);
      EXPECT_EQ(radio_losses(*radio, 32, 20, 100).lost, 1.0);
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(change_error({{"sensitivity", "-120"}, {"exponent", "steep"}}),
            "w.yaml:4:7: exponent: expected a number between 0 and 100, got 'steep'");
  EXPECT_EQ(change_error({{"tx_power", "5"}, {"modulation", "fsk"}}), "w.yaml:4:7: modulation must be bpsk or qpsk, got 'fsk'");
  EXPECT_EQ(change_error({{"reference_distance", "0"}}), "w.yaml:3:7: reference_distance must be between 1e-09 and 1e+06, got 0");
  EXPECT_EQ(change_error({{"shadowing", "-1"}}), "w.yaml:3:7: shadowing must be between 0 and 1000, got -1");
}

TEST(Radio, EveryParameterCanChange) {
  // At 10 m with the defaults: -67 dBm. Each change moves the RSSI or the outcome as its
  // formula says.
  const auto rssi_at_10m = [](const std::vector<Parameter>& changed) {
    auto radio = stage("radio", {{"shadowing", "0"}}, 3);
    radio->change(parameters(changed));
    return radio_losses(*radio, 10, 20, 1).rssi;
  };
  EXPECT_EQ(rssi_at_10m({}), -40 - 27.0);
  EXPECT_EQ(rssi_at_10m({{"tx_power", "10"}}), 10 - 40 - 27.0);
  EXPECT_EQ(rssi_at_10m({{"reference_loss", "30"}}), -30 - 27.0);
  EXPECT_EQ(rssi_at_10m({{"exponent", "2"}}), -40 - 20.0);
  EXPECT_EQ(rssi_at_10m({{"reference_distance", "10"}}), -40.0);
  // Shadowing, noise floor, sensitivity, modulation, overhead: through the outcomes.
  auto radio = stage("radio", {{"shadowing", "0"}, {"sensitivity", "-1000"}}, 4);
  EXPECT_EQ(radio_losses(*radio, 20, 20, 200).lost, 0.0);  // SNR 19.9 dB: clean
  radio->change(parameters({{"noise_floor", "-75"}}));     // SNR -0.1 dB: everything lost
  EXPECT_EQ(radio_losses(*radio, 20, 20, 200).lost, 1.0);
  radio->change(parameters({{"noise_floor", "-83"}, {"overhead", "0"}}));
  const double bpsk = radio_losses(*radio, 20, 20, 4000).lost;
  radio->change(parameters({{"modulation", "qpsk"}}));
  const double qpsk = radio_losses(*radio, 20, 20, 4000).lost;
  EXPECT_GT(qpsk, bpsk + 0.1) << "QPSK needs 3 dB more";
  radio->change(parameters({{"sensitivity", "-60"}}));
  const RadioOutcome cut = radio_losses(*radio, 20, 20, 10);
  EXPECT_EQ(cut.lost, 1.0);
  EXPECT_EQ(cut.reason, "below sensitivity");
  radio->change(parameters({{"shadowing", "20"}}));  // now and then 20 dB above the mean
  EXPECT_LT(radio_losses(*radio, 20, 20, 2000).lost, 1.0);
}

// The standard normal quantile, independently of the stage's: Newton's method on
// Phi(z) = erfc(-z / sqrt 2) / 2, in the lower tail (where erfc is accurate) and mirrored.
double normal_quantile_by_newton(double p) {
  if (p > 0.5) return -normal_quantile_by_newton(1 - p);
  double z = -std::sqrt(-2 * std::log(p));  // below the quantile: Newton then rises to it
  for (int k = 0; k < 100; ++k) {
    const double step = (0.5 * std::erfc(-z / std::sqrt(2.0)) - p) / (std::exp(-z * z / 2) / std::sqrt(2 * 3.141592653589793));
    z -= step;
    if (std::abs(step) <= 1e-15 * std::max(1.0, std::abs(z))) break;
  }
  return z;
}

void each_decision_is_the_formulas(bool qpsk) {
  SCOPED_TRACE(qpsk ? "qpsk" : "bpsk");
  const std::uint64_t seed = 11;
  auto radio = stage("radio", {{"exponent", "3"}, {"shadowing", "5"}, {"noise_floor", "-90"}, {"sensitivity", "-97"},
                               {"modulation", qpsk ? "qpsk" : "bpsk"}}, seed);
  LinkRandom random(seed);
  const std::size_t n = 40;
  World w(n);
  std::mt19937_64 dice(9);
  std::uniform_real_distribution<double> at(0, 60);
  for (std::size_t i = 0; i < n; ++i) w.place(i, at(dice), at(dice), inf);
  w.place(1, w.views[0].x, w.views[0].y, inf);  // distance 0
  FilterTable table;
  table.reset(n);
  update(*radio, w.snapshot(), table);
  const std::vector<std::uint8_t> payload(5000, 0);
  std::size_t lost = 0, pairs = 0, at_a_boundary = 0;
  for (std::uint64_t k = 0; k < 3000; ++k) {
    const AgentId s = static_cast<AgentId>(dice() % n);
    const std::size_t bytes = dice() % 2 ? dice() % 60 : dice() % 5001;
    const MessageInfo m{k, s, true, "t", "T", std::span(payload.data(), bytes), 0.0, 0, k};
    for (AgentId r = 0; r < n; ++r) {
      if (r == s || dice() % 3) continue;
      // The shadowing from the first draw (0 counts as the smallest draw above it), the error
      // from the second.
      const auto [u1, u2] = random.uniforms<2>(m, r);
      const double dx = w.views[r].x - w.views[s].x, dy = w.views[r].y - w.views[s].y, d = std::sqrt(dx * dx + dy * dy);
      const double power = -40 - 10.0 * 3 * std::log10(std::max(d, 1.0)) - 5 * normal_quantile_by_newton(std::max(u1, 0x1.0p-53));
      const double snr = std::pow(10.0, (power + 90) / 10.0);
      const double ber = 0.5 * std::erfc(std::sqrt(qpsk ? snr / 2 : snr));
      const double per = -std::expm1(8.0 * (static_cast<double>(bytes) + 16) * std::log1p(-ber));
      const char* expected = power < -97 ? "below sensitivity" : u2 < per ? "packet error" : "";
      Verdict v;
      radio->forward(m, r, v);
      // The formula's, to rounding: each side computes it in its own way.
      ASSERT_NEAR(v.rssi(), power, 1e-9) << k << ": " << s << " -> " << r;
      ++pairs;
      if (std::abs(power + 97) < 1e-9 || std::abs(u2 - per) <= 1e-9 * per) {  // a decision rounding may turn
        ++at_a_boundary;
        continue;
      }
      ASSERT_EQ(v.reason(), expected) << k << ": " << s << " -> " << r << ", " << bytes << " bytes";
      lost += v.dropped();
    }
  }
  EXPECT_GT(lost, pairs / 10);
  EXPECT_LT(lost, pairs * 9 / 10);
  EXPECT_LT(at_a_boundary, pairs / 1000);
}

// Decision by decision, the radio follows its documented formula with its two draws per
// message and link (LinkRandom with the stage's seed), over distances from 0 to beyond the
// sensitivity and sizes from 0 to 5000 bytes: clean links, noisy links, lost links. (It
// settles most decisions without computing the packet error rate: never otherwise.)
TEST(Radio, EachDecisionIsTheFormulasWithItsDraws) {
  for (const bool qpsk : {false, true}) each_decision_is_the_formulas(qpsk);
}

// ---------------------------------------------------------------------------------------
// LinkRandom

// The draws as defined: SplitMix64 from a key made of the seed, the link and the sender's
// number for the message.
double reference_draw(std::uint64_t seed, AgentId sender, AgentId receiver, std::uint64_t sequence, std::uint32_t k) {
  const auto mix = [](std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  };
  const std::uint64_t link = (static_cast<std::uint64_t>(sender) << 32) | receiver;
  const std::uint64_t key = mix(seed ^ mix(link + 0x9e3779b97f4a7c15ull) ^ (sequence * 0xd1b54a32d192ed03ull));
  return static_cast<double>(mix(key + (k + 1) * 0x9e3779b97f4a7c15ull) >> 11) * 0x1.0p-53;
}

MessageInfo message_numbered(AgentId sender, std::uint64_t sequence) {
  MessageInfo m;
  m.sender = sender;
  m.sequence = sequence;
  return m;
}

TEST(LinkRandom, AMessagesDrawsDependOnlyOnTheSeedTheLinkAndTheSendersNumberForIt) {
  const LinkRandom random(42);
  std::mt19937_64 dice(1);
  for (int n = 0; n < 20000; ++n) {
    const AgentId sender = static_cast<AgentId>(dice() % 50) + (n % 97 == 0 ? 100000 : 0);
    const AgentId receiver = static_cast<AgentId>(dice() % 200);
    const std::uint64_t sequence = dice() % 1000;
    const std::uint32_t k = static_cast<std::uint32_t>(dice() % 4);
    MessageInfo m = message_numbered(sender, sequence);
    // What else the message carries does not count: nor does any draw asked for before.
    m.id = dice();
    m.broadcast = dice() % 2;
    m.topic = n % 2 ? "pose" : "";
    m.sent_at = static_cast<double>(dice() % 100);
    m.sent_step = dice() % 100;
    const double expected = reference_draw(42, sender, receiver, sequence, k);
    ASSERT_EQ(random.uniform(m, receiver, k), expected) << sender << " -> " << receiver << ", message " << sequence << ", draw " << k;
    ASSERT_EQ(random.uniforms<4>(m, receiver)[k], expected);
    ASSERT_EQ(random.uniform_in(m, receiver, -2, 3, k), -2 + 5 * expected);
  }
  EXPECT_EQ(random.uniform(message_numbered(3, 7), 4), reference_draw(42, 3, 4, 7, 0));
  EXPECT_NE(LinkRandom(43).uniform(message_numbered(3, 7), 4), random.uniform(message_numbered(3, 7), 4));
  EXPECT_NE(random.uniform(message_numbered(4, 7), 3), random.uniform(message_numbered(3, 7), 4));  // a link has a direction
}

// Uniform on [0, 1), whatever varies: the sender's message number on one link, the receiver of
// one message, the draw of one message on one link; and one message's draw is not correlated
// with the next message's on the link. A chi-squared test over 20 bins (19 degrees of freedom:
// above 48 with probability 1e-4) and a bound of 4 standard errors on the correlation.
TEST(LinkRandom, DrawsAreUniformAndUncorrelatedAlongEveryKey) {
  const LinkRandom random(7);
  constexpr std::size_t draws = 100000, bins = 20;
  const auto chi_squared = [&](auto&& draw) {
    std::array<double, bins> count{};
    for (std::size_t n = 0; n < draws; ++n) {
      const double u = draw(n);
      EXPECT_GE(u, 0.0);
      EXPECT_LT(u, 1.0);
      count[static_cast<std::size_t>(u * bins)] += 1;
    }
    double chi = 0;
    for (double c : count) chi += (c - draws / bins) * (c - draws / bins) / (draws / bins);
    return chi;
  };
  EXPECT_LT(chi_squared([&](std::size_t n) { return random.uniform(message_numbered(5, n), 6); }), 48);
  EXPECT_LT(chi_squared([&](std::size_t n) { return random.uniform(message_numbered(5, 9), static_cast<AgentId>(n)); }), 48);
  EXPECT_LT(chi_squared([&](std::size_t n) { return random.uniform(message_numbered(5, 9), 6, static_cast<std::uint32_t>(n)); }), 48);
  double sum = 0;
  for (std::size_t n = 0; n < draws; ++n)
    sum += (random.uniform(message_numbered(5, n), 6) - 0.5) * (random.uniform(message_numbered(5, n + 1), 6) - 0.5);
  const double correlation = sum / draws * 12;  // a uniform's variance is 1/12
  EXPECT_LT(std::abs(correlation), 4 / std::sqrt(static_cast<double>(draws)));
}

// ---------------------------------------------------------------------------------------
// line_of_sight

// Segment a-b crosses wall w: solved for the two segments' parameters, written apart from the
// plugin's orientation tests. Random worlds have no touching cases.
bool crosses(double ax, double ay, double bx, double by, const Wall& w) {
  const double rx = bx - ax, ry = by - ay, sx = w.x2 - w.x1, sy = w.y2 - w.y1;
  const double d = rx * sy - ry * sx;
  if (d == 0) return false;
  const double t = ((w.x1 - ax) * sy - (w.y1 - ay) * sx) / d, u = ((w.x1 - ax) * ry - (w.y1 - ay) * rx) / d;
  return t >= 0 && t <= 1 && u >= 0 && u <= 1;
}

TEST(LineOfSight, MatchesBruteForceOnRandomWorlds) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    std::mt19937_64 random(seed);
    std::uniform_real_distribution<double> at(0, 30), length(1, 8), angle(0, 6.283185307179586);
    World w(40);
    for (std::size_t i = 0; i < 40; ++i) w.place(i, at(random), at(random), inf);
    w.views[7].x = w.views[7].y = nan;  // one agent with no position
    std::vector<Wall> walls;
    for (int k = 0; k < 15; ++k) {
      const double x = at(random), y = at(random), l = length(random), a = angle(random);
      walls.push_back({x, y, x + l * std::cos(a), y + l * std::sin(a)});
    }
    AgentStates states = w.snapshot();
    states.walls = walls;
    auto los = stage("line_of_sight", {}, 1, 40);
    FilterTable table;
    table.reset(40);
    update(*los, states, table);
    std::size_t blocked = 0;
    for (AgentId s = 0; s < 40; ++s)
      for (AgentId r = 0; r < 40; ++r) {
        bool expected = true;
        if (s != r && s != 7 && r != 7)
          for (const Wall& wall : walls) expected = expected && !crosses(w.views[s].x, w.views[s].y, w.views[r].x, w.views[r].y, wall);
        EXPECT_EQ(table.allows(s, r), expected) << "seed " << seed << ": " << s << " -> " << r;
        blocked += !expected;
      }
    EXPECT_GT(blocked, 100u) << "walls block a good part of the pairs";
  }
}

// With wall_loss nothing is blocked: each wall between sender and receiver costs that many dB
// in forward(), for a radio after it to subtract.
TEST(LineOfSight, WithAWallLossWallsAttenuateInsteadOfBlocking) {
  World w(5);
  w.place(0, 0, 0, inf);
  w.place(1, 9, 0, inf);   // behind the walls x = 3 and x = 6
  w.place(2, 4, 0, inf);   // behind x = 3 only
  w.place(3, 0, 5, inf);   // in sight
  w.views[4].x = w.views[4].y = nan;  // nowhere
  const std::vector<Wall> walls = {{3, -1, 3, 1}, {6, -1, 6, 1}};
  AgentStates states = w.snapshot();
  states.walls = walls;
  auto los = stage("line_of_sight", {{"wall_loss", "10"}}, 1, 5);
  FilterTable table;
  table.reset(5);
  update(*los, states, table);
  for (AgentId s = 0; s < 5; ++s) EXPECT_TRUE(table.hears_everyone(s)) << s << ": no one is filtered out";
  const std::vector<std::uint8_t> bytes(8, 0);
  const MessageInfo m{0, 0, true, "t", "T", bytes, 0.0, 0};
  const auto attenuation = [&](AgentId receiver, double before) {
    Verdict v;
    v.reset(0, before);
    los->receive(m, v);
    los->forward(m, receiver, v);
    EXPECT_FALSE(v.dropped());
    return v.attenuation();
  };
  EXPECT_EQ(attenuation(1, 0), 20.0);
  EXPECT_EQ(attenuation(1, 1.5), 21.5) << "added to what came before";
  EXPECT_EQ(attenuation(2, 0), 10.0);
  EXPECT_EQ(attenuation(3, 0), 0.0);
  EXPECT_EQ(attenuation(4, 0), 0.0) << "an agent without a position is not attenuated";

  // Blocking stays the default.
  auto blocking = stage("line_of_sight", {}, 1, 5);
  table.reset(5);
  update(*blocking, states, table);
  EXPECT_FALSE(table.allows(0, 1));
  EXPECT_FALSE(table.allows(0, 2));
  EXPECT_TRUE(table.allows(0, 3));
  EXPECT_TRUE(table.allows(0, 4));
  Verdict v;
  blocking->forward(m, 3, v);
  EXPECT_EQ(v.attenuation(), 0.0);
  EXPECT_EQ(init_error("line_of_sight", {{"wall_loss", "-3"}}), "w.yaml:3:7: wall_loss must be between 0 and 1e+06, got -3");
  EXPECT_EQ(init_error("line_of_sight", {{"wall_loss", "thick"}}),
            "w.yaml:3:7: wall_loss: expected a number between 0 and 1e+06, got 'thick'");
  auto written_out = stage("line_of_sight", {{"wall_loss", "none"}}, 1, 5);  // the default, written out: walls block
  table.reset(5);
  update(*written_out, states, table);
  EXPECT_FALSE(table.allows(0, 1));
}

// wall_loss changes during a run, to or from none: blocking and attenuating switch at once.
TEST(LineOfSight, WallLossCanChangeAndABadValueFailsNamingIt) {
  World w(2);
  w.place(0, 0, 0, inf);
  w.place(1, 9, 0, inf);  // behind the walls x = 3 and x = 6
  const std::vector<Wall> walls = {{3, -1, 3, 1}, {6, -1, 6, 1}};
  AgentStates states = w.snapshot();
  states.walls = walls;
  auto los = stage("line_of_sight", {}, 1, 2);
  const std::vector<std::uint8_t> bytes(8, 0);
  const MessageInfo m{0, 0, true, "t", "T", bytes, 0.0, 0};
  // Whether 0 reaches 1 in the table, and the attenuation forward() then adds.
  const auto outcome = [&] {
    FilterTable table;
    table.reset(2);
    update(*los, states, table);
    Verdict v;
    los->forward(m, 1, v);
    return std::pair{table.allows(0, 1), v.attenuation()};
  };
  EXPECT_EQ(outcome(), std::pair(false, 0.0));
  los->change(parameters({{"wall_loss", "7.5"}}));
  EXPECT_EQ(outcome(), std::pair(true, 15.0));
  los->change(parameters({}));  // nothing given: nothing changes
  EXPECT_EQ(outcome(), std::pair(true, 15.0));
  try {
    los->change(parameters({{"wall_loss", "-3"}}));
    ADD_FAILURE() << "a negative wall_loss was taken";
  } catch (const ParameterError& e) {
    EXPECT_EQ(std::string(e.what()), "w.yaml:3:7: wall_loss must be between 0 and 1e+06, got -3");
  }
  EXPECT_EQ(outcome(), std::pair(true, 15.0)) << "a bad change keeps the value";
  los->change(parameters({{"wall_loss", "none"}}));
  EXPECT_EQ(outcome(), std::pair(false, 0.0));
}

// After range, a sender gathers the walls around its receivers once for all of them; the
// pairs it blocks are those the brute force blocks, also with receivers spread over many
// cells (each pair then looks up its own) and agents outside the walls' grid.
TEST(LineOfSight, AfterRangeMatchesBruteForceNearAndFar) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    std::mt19937_64 random(seed);
    std::uniform_real_distribution<double> at(0, 200), angle(0, 6.283185307179586);
    const std::size_t n = 300;
    World w(n);
    for (std::size_t i = 0; i < n; ++i) w.place(i, at(random) - 20, at(random) - 20, inf);
    w.views[9].x = w.views[9].y = nan;
    std::vector<Wall> walls;
    for (int k = 0; k < 60; ++k) {
      const double x = at(random), y = at(random), a = angle(random);
      walls.push_back({x, y, x + 12 * std::cos(a), y + 12 * std::sin(a)});
    }
    AgentStates states = w.snapshot();
    states.walls = walls;
    auto los = stage("line_of_sight", {}, 1, n);
    FilterTable table;
    table.reset(n);
    for (AgentId s = 0; s < n; ++s) {
      const double radius = s % 3 == 0 ? 15 : s % 3 == 1 ? 60 : 400;  // a few cells, many, everyone
      std::vector<AgentId> near;
      for (AgentId r = 0; r < n; ++r)
        if (!placed(w.views[s]) || !placed(w.views[r]) || std::hypot(w.views[r].x - w.views[s].x, w.views[r].y - w.views[s].y) <= radius)
          near.push_back(r);
      table.restrict_to(s, near);
    }
    const FilterTable in_range = table;
    update(*los, states, table);
    std::size_t blocked = 0;
    for (AgentId s = 0; s < n; ++s)
      for (AgentId r = 0; r < n; ++r) {
        bool expected = in_range.allows(s, r);
        if (expected && s != r && s != 9 && r != 9)
          for (const Wall& wall : walls) expected = expected && !crosses(w.views[s].x, w.views[s].y, w.views[r].x, w.views[r].y, wall);
        ASSERT_EQ(table.allows(s, r), expected) << "seed " << seed << ": " << s << " -> " << r;
        blocked += in_range.allows(s, r) && !expected;
      }
    EXPECT_GT(blocked, 1000u);
  }
}

TEST(LineOfSight, AfterRangeItOnlyTakesAway) {
  World w(3);
  w.place(0, 0, 0, 10);
  w.place(1, 5, 0, 10);  // behind the wall x = 2
  w.place(2, 0, 5, 10);  // in sight
  const std::vector<Wall> walls = {{2, -1, 2, 1}};
  AgentStates states = w.snapshot();
  states.walls = walls;
  FilterTable table;
  table.reset(3);
  const std::vector<AgentId> in_range = {1, 2};
  table.restrict_to(0, in_range);
  auto los = stage("line_of_sight", {}, 1, 3);
  update(*los, states, table);
  EXPECT_FALSE(table.allows(0, 1));
  EXPECT_TRUE(table.allows(0, 2));
  EXPECT_TRUE(table.hears_everyone(2) || table.allows(2, 1)) << "2 sees 1 past the wall's end";
}

// ---------------------------------------------------------------------------------------
// delay

TEST(Delay, WithoutJitterExactlyTheMeanAddedToWhatCameBefore) {
  auto delay = stage("delay", {{"mean", "0.05"}});
  const std::vector<std::uint8_t> bytes(8, 0);
  Verdict v;
  for (std::uint64_t id = 0; id < 50; ++id) {
    const MessageInfo m{id, static_cast<AgentId>(id % 5), true, "t", "T", bytes, 0.0, 0, id / 5};
    v.reset(0);
    delay->receive(m, v);
    delay->forward(m, 7, v);
    EXPECT_EQ(v.delay(), 0.05);
    v.reset(0.02);
    delay->forward(m, 8, v);
    EXPECT_EQ(v.delay(), 0.02 + 0.05);
    EXPECT_FALSE(v.dropped());
  }
  auto fallback = stage("delay");
  v.reset(0);
  const MessageInfo m{0, 0, true, "t", "T", bytes, 0.0, 0};
  fallback->forward(m, 1, v);
  EXPECT_EQ(v.delay(), 0.05);  // the default mean
}

TEST(Delay, JitterStaysWithinItsBoundsAndIsReproducible) {
  auto a = stage("delay", {{"mean", "0.05"}, {"jitter", "0.02"}}, 8);
  auto b = stage("delay", {{"mean", "0.05"}, {"jitter", "0.02"}}, 8);
  const std::vector<std::uint8_t> bytes(8, 0);
  double lo = inf, hi = -inf, sum = 0;
  const int pairs = 20000;
  Verdict v, w;
  for (int k = 0; k < pairs; ++k) {
    const MessageInfo m{static_cast<std::uint64_t>(k), static_cast<AgentId>(k % 13), true, "t", "T", bytes, 0.0, 0, static_cast<std::uint64_t>(k / 13)};
    v.reset(0);
    a->forward(m, static_cast<AgentId>(k % 7), v);
    w.reset(0);
    b->forward(m, static_cast<AgentId>(k % 7), w);
    EXPECT_EQ(v.delay(), w.delay());
    lo = std::min(lo, v.delay());
    hi = std::max(hi, v.delay());
    sum += v.delay();
  }
  EXPECT_GE(lo, 0.05 - 0.02);
  EXPECT_LE(hi, 0.05 + 0.02);
  EXPECT_LT(lo, 0.0301);  // the whole interval is used
  EXPECT_GT(hi, 0.0699);
  // Uniform on [0.03, 0.07]: standard deviation 0.04 / sqrt(12).
  EXPECT_NEAR(sum / pairs, 0.05, 4 * 0.04 / std::sqrt(12.0) / std::sqrt(static_cast<double>(pairs)));
}

TEST(Delay, JitterLargerThanTheMeanIsClampedAtZero) {
  auto delay = stage("delay", {{"mean", "0.01"}, {"jitter", "0.05"}}, 3);
  const std::vector<std::uint8_t> bytes(8, 0);
  int zeros = 0;
  Verdict v;
  for (int k = 0; k < 10000; ++k) {
    const MessageInfo m{static_cast<std::uint64_t>(k), 1, true, "t", "T", bytes, 0.0, 0, static_cast<std::uint64_t>(k)};
    v.reset(0);
    delay->forward(m, 2, v);
    EXPECT_GE(v.delay(), 0.0);
    EXPECT_LE(v.delay(), 0.06);
    zeros += v.delay() == 0.0;
  }
  EXPECT_NEAR(zeros, 4000, 4 * std::sqrt(10000 * 0.4 * 0.6));  // P(u < -0.01) = 0.4
}

TEST(Delay, ParameterErrorsNameTheirPlace) {
  EXPECT_EQ(init_error("delay", {{"mean", "-1"}}), "w.yaml:3:7: mean must be a finite number of seconds >= 0, got -1");
  EXPECT_EQ(init_error("delay", {{"mean", "0.1"}, {"jitter", "soon"}}),
            "w.yaml:4:7: jitter: expected a duration in seconds, got 'soon'");
}

// ---------------------------------------------------------------------------------------
// bandwidth

// One message through a stage the way the router passes it: receive() once, then forward()
// per receiver; returns the total delay per receiver (negative when dropped).
struct Passage {
  bool dropped_on_send = false;
  std::vector<double> delays;  // per receiver, -1 when dropped
  std::string reason;
};
Passage pass(FilterModule& stage, const MessageInfo& m, const std::vector<AgentId>& receivers) {
  Passage out;
  Verdict v;
  v.reset(0);
  stage.receive(m, v);
  if (v.dropped()) {
    out.dropped_on_send = true;
    out.reason = v.reason();
    out.delays.assign(receivers.size(), -1);
    return out;
  }
  const double message_delay = v.delay();
  for (AgentId r : receivers) {
    v.reset(message_delay);  // forward() sees the delay accumulated so far, as in the router
    stage.forward(m, r, v);
    if (v.dropped()) out.reason = v.reason();
    out.delays.push_back(v.dropped() ? -1 : v.delay());
  }
  return out;
}

TEST(Bandwidth, UnlimitedAddsNothing) {
  auto bandwidth = stage("bandwidth", {}, 1, 4);
  const std::vector<std::uint8_t> bytes(1000, 0);
  for (std::uint64_t id = 0; id < 100; ++id) {
    const MessageInfo m{id, 0, true, "t", "T", bytes, 0.0, 0};
    EXPECT_EQ(pass(*bandwidth, m, {1, 2, 3}).delays, (std::vector<double>{0, 0, 0}));
  }
}

TEST(Bandwidth, HandComputedQueueing) {
  // 1000 B/s out, 500 B/s in, 100-byte messages plus 25 bytes of overhead, from 0 to 1 and 2.
  auto bandwidth = stage("bandwidth", {{"sender_rate", "1000"}, {"receiver_rate", "500"}, {"overhead", "25"}}, 1, 3);
  const std::vector<std::uint8_t> bytes(100, 0);
  // First message at t = 0: sent in 0.125 s, then received in 0.25 s.
  const Passage first = pass(*bandwidth, MessageInfo{0, 0, true, "t", "T", bytes, 0.0, 0}, {1, 2});
  EXPECT_DOUBLE_EQ(first.delays[0], 0.375);
  EXPECT_DOUBLE_EQ(first.delays[1], 0.375);
  // Second at t = 0.01: waits for the transmitter until 0.125, sent at 0.25; the receivers are
  // busy until 0.375, so it is received at 0.625: 0.615 after it was sent.
  const Passage second = pass(*bandwidth, MessageInfo{1, 0, true, "t", "T", bytes, 0.01, 1}, {1, 2});
  EXPECT_DOUBLE_EQ(second.delays[0], 0.615);
  // A message from 1 to 2 at t = 1: both idle again.
  const Passage third = pass(*bandwidth, MessageInfo{2, 1, false, "t", "T", bytes, 1.0, 100}, {2});
  EXPECT_DOUBLE_EQ(third.delays[0], 0.375);
}

// Offers `per_step` messages of `size` bytes from each sender at every step of 0.01 s for
// `seconds`, to `receivers`; returns the bytes that finished (delivered) by then, per receiver.
std::vector<double> saturate(FilterModule& stage, std::vector<AgentId> senders, std::vector<AgentId> receivers, std::size_t size,
                             double seconds, std::size_t* dropped = nullptr) {
  const std::vector<std::uint8_t> bytes(size, 0);
  std::vector<double> delivered(receivers.size(), 0.0);
  std::uint64_t id = 0;
  const auto steps = static_cast<std::uint64_t>(std::llround(seconds / 0.01));
  for (std::uint64_t k = 0; k < steps; ++k)
    for (AgentId s : senders) {
      const double t = 0.01 * static_cast<double>(k);
      std::vector<AgentId> to;
      for (AgentId r : receivers)
        if (r != s) to.push_back(r);
      const Passage p = pass(stage, MessageInfo{id++, s, true, "t", "T", bytes, t, k}, to);
      for (std::size_t j = 0; j < to.size(); ++j) {
        if (p.delays[j] < 0) {
          if (dropped) ++*dropped;
          EXPECT_EQ(p.reason, "bandwidth queue full");
          continue;
        }
        if (t + p.delays[j] <= seconds + 1e-9)
          delivered[static_cast<std::size_t>(std::find(receivers.begin(), receivers.end(), to[j]) - receivers.begin())] +=
              static_cast<double>(size);
      }
    }
  return delivered;
}

TEST(Bandwidth, SaturatedSenderDeliversItsRate) {
  // 200-byte messages at 100 per second (20 kB/s offered) through a 3 kB/s transmitter.
  auto bandwidth = stage("bandwidth", {{"sender_rate", "3000"}}, 1, 2);
  const std::vector<double> got = saturate(*bandwidth, {0}, {1}, 200, 20.0);
  EXPECT_NEAR(got[0] / 20.0, 3000.0, 0.05 * 3000.0);
  EXPECT_NEAR(got[0] / 20.0, 3000.0, 200.0 / 20.0);  // in fact to one message
}

TEST(Bandwidth, SaturatedReceiverDeliversItsRate) {
  // Five senders, one message per step each, into a 2 kB/s receiver; the others are idle.
  auto bandwidth = stage("bandwidth", {{"receiver_rate", "2000"}}, 1, 6);
  const std::vector<double> got = saturate(*bandwidth, {1, 2, 3, 4, 5}, {0}, 100, 20.0);
  EXPECT_NEAR(got[0] / 20.0, 2000.0, 0.05 * 2000.0);
}

TEST(Bandwidth, ABroadcastUsesTheTransmitterOnce) {
  // 1000 B/s out, unlimited in: one 100-byte broadcast to 50 receivers takes 0.1 s for all.
  auto bandwidth = stage("bandwidth", {{"sender_rate", "1000"}}, 1, 51);
  std::vector<AgentId> receivers;
  for (AgentId r = 1; r <= 50; ++r) receivers.push_back(r);
  const std::vector<std::uint8_t> bytes(100, 0);
  const Passage p = pass(*bandwidth, MessageInfo{0, 0, true, "t", "T", bytes, 0.0, 0}, receivers);
  for (double d : p.delays) EXPECT_DOUBLE_EQ(d, 0.1);
}

TEST(Bandwidth, TheQueueBoundDropsTheExcessAndBoundsTheDelay) {
  // 1000 B/s, 100-byte messages every 0.01 s (10x the rate), at most 1050 bytes queued (not a
  // multiple of the message, so that no decision sits on the boundary): the transmitter takes
  // the messages of steps 0 to 10, then one per 0.1 s (steps 15, 25, ..., 995), and no
  // accepted message is done later than queue / rate = 1.05 s after its sending.
  auto bandwidth = stage("bandwidth", {{"sender_rate", "1000"}, {"queue", "1050"}}, 1, 2);
  const std::vector<std::uint8_t> bytes(100, 0);
  int accepted = 0, dropped = 0;
  double worst = 0;
  for (std::uint64_t k = 0; k < 1000; ++k) {
    const Passage p = pass(*bandwidth, MessageInfo{k, 0, true, "t", "T", bytes, 0.01 * static_cast<double>(k), k}, {1});
    if (p.dropped_on_send) {
      ++dropped;
      EXPECT_EQ(p.reason, "bandwidth queue full");
    } else {
      ++accepted;
      worst = std::max(worst, p.delays[0]);
    }
  }
  EXPECT_LE(worst, 1.05 + 1e-9);
  EXPECT_GT(worst, 1.04);
  EXPECT_EQ(accepted, 11 + 99);
  EXPECT_EQ(accepted + dropped, 1000);
  // On the receiving side the bound drops per receiver.
  auto in = stage("bandwidth", {{"receiver_rate", "1000"}, {"queue", "500"}}, 1, 3);
  std::size_t lost = 0;
  const std::vector<double> got = saturate(*in, {1, 2}, {0}, 100, 10.0, &lost);
  EXPECT_NEAR(got[0] / 10.0, 1000.0, 50.0);
  EXPECT_GT(lost, 1700u);  // 2000 offered, about 104 taken
}

TEST(Bandwidth, AMessageLargerThanTheQueueIsAlwaysDropped) {
  auto bandwidth = stage("bandwidth", {{"sender_rate", "1000"}, {"queue", "50"}, {"overhead", "8"}}, 1, 2);
  const std::vector<std::uint8_t> bytes(45, 0);
  EXPECT_TRUE(pass(*bandwidth, MessageInfo{0, 0, true, "t", "T", bytes, 0.0, 0}, {1}).dropped_on_send);
  const std::vector<std::uint8_t> small(42, 0);
  EXPECT_FALSE(pass(*bandwidth, MessageInfo{1, 0, true, "t", "T", small, 0.0, 0}, {1}).dropped_on_send);
}

TEST(Bandwidth, ParameterErrorsNameTheirPlace) {
  EXPECT_EQ(init_error("bandwidth", {{"sender_rate", "-5"}}), "w.yaml:3:7: sender_rate must be a finite number of bytes/s >= 0, got -5");
  EXPECT_EQ(init_error("bandwidth", {{"sender_rate", "10"}, {"queue", "lots"}}),
            "w.yaml:4:7: queue: expected a number of bytes, got 'lots'");
}

}  // namespace

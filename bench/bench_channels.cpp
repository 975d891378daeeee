// What each bundled channel stage costs per message, and per (message, receiver) pair where
// that is its unit (issue 5, section 5). Measured through the real MessageRouter::route()
// with the real plugins loaded by dlopen (ChannelChain, PluginLoader), no control laws.
//
// How. Each "lane" is a MessageRouter over the same StateDatabase, with its own chain and
// mailboxes. At every step the agents move (slow unicycle circles, as in bench_beacons) and a
// tenth of them broadcast one 41-byte message (a beacon's size), the block of ids a beacon
// with offset 0.1*i/N would send in. Only route() is timed; after it, as the engine does before
// the next control step, deliver() hands out what is due (untimed). For a chain A:
//   - lane A routes the broadcasts through the chain;
//   - lane B, with COMMUNICATION [ideal], routes the same messages 20 steps later (when all
//     of A's deliveries of them are in), each *directed* to exactly the receivers A delivered
//     it to.
// t(A) - t(B) per message is then what the chain costs the router beyond sending and
// scheduling what survives: the filter (updateFilter), every receive/forward call, the
// bookkeeping of its drops and the candidates it dropped. A stage's own figure:
//   alone          COMMUNICATION [stage]:          t(A) - t(B)
//   after range    COMMUNICATION [range, stage]:   (t(A) - t(B)) - (t(R) - t(B_R)), R = [range]
//                  and B_R its directed twin, all four routed in the same steps.
// Each lane's time is that of its median step (robust against a step another process
// preempted). Per message, or per pair offered to the stage: alone, every other agent (N - 1 per
// message); after range, the pairs range let through. (For range itself and for schedule's
// cut the unit is the message: they restrict a sender's row at once.)
// Worlds: "alone" N = 1,000 at random in a square of 316 m (the beacons' density, 0.01 per
// m^2, COMMUNICATION_AREA circle(10), used by range only), every broadcast offered to the 999
// others; "after range" N = 10,000 in 1 km x 1 km, about 3.1 pairs per message.
// Walls for line_of_sight: centres uniform in the square, directions uniform, length side/20
// (50 m at 1 km), from a fixed seed.
//
// Usage: bench_channels [SECONDS per case, default 1] [RUNS, default 3] [CASES, default all:
//        alone, range (the 10,000-agent world), or any text a case's label contains, e.g. radio]
// With RUNS > 1 each run makes every case in turn (fresh routers), then medians (min-max).
// BENCH_WAIT_IDLE=1 waits before each run until the CPUs were >= 90% idle over 3 s.
#include "channel_chain.hpp"
#include "engine.hpp"
#include "measure.hpp"
#include "message_router.hpp"
#include "scenario.hpp"
#include "state_database.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace ascari;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

const std::string behaviors = R"(
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
)";

// The agents at random in a SIDE x SIDE square, like bench_beacons' (no control law: the bench
// moves them and fills their outboxes itself).
std::string agents_world(std::size_t agents, double side) {
  return fmt::format(R"(
WORLD:
  TIME_STEP: 0.01
  SEED: 1
  N: {}
  SIDE: {}
{}
  AGENTS:
  - agent: b
    COUNT: N
    BEHAVIOR: unicycle
    COMMUNICATION_AREA: circle(10)
    INITIAL: {{x: 'rand(0, SIDE)', y: 'rand(0, SIDE)', theta: 'rand(-pi, pi)'}}
)",
                     agents, side, behaviors);
}

// The stages measured, as COMMUNICATION items (without the leading range).
struct Stage {
  std::string label;  // as printed
  std::string items;  // YAML list items, indented for WORLD
  std::size_t walls = 0;
};

const std::string radio_items = R"(  - plugin: radio
    exponent: 3.5
    shadowing: 6
    noise_floor: -80
    sensitivity: -85
)";

std::vector<Stage> stages() {
  return {
      {"ideal", "  - plugin: ideal\n"},
      {"drop (probability 0.1)", "  - plugin: drop\n    probability: 0.1\n"},
      {"delay (mean 0.05, jitter 0.01)", "  - plugin: delay\n    mean: 0.05\n    jitter: 0.01\n"},
      {"bandwidth (10 kB/s out, 1 MB/s in, overhead 20)",
       "  - plugin: bandwidth\n    sender_rate: 10000\n    receiver_rate: 1000000\n    overhead: 20\n"},
      {"burst_loss (defaults)", "  - plugin: burst_loss\n"},
      {"radio (exponent 3.5, shadowing 6, noise -80, sensitivity -85)", radio_items},
      {"schedule (loss 0.1)", "  - plugin: schedule\n    events:\n    - {from: 0, loss: 0.1}\n"},
      {"schedule (cut b_1..4* | b_5..9*)",
       "  - plugin: schedule\n    events:\n    - {from: 0, cut: [['b_1*', 'b_2*', 'b_3*', 'b_4*'], ['b_5*', 'b_6*', 'b_7*', 'b_8*', 'b_9*']]}\n"},
      {"line_of_sight (0 walls)", "  - plugin: line_of_sight\n", 0},
      {"line_of_sight (20 walls)", "  - plugin: line_of_sight\n", 20},
      {"line_of_sight (200 walls)", "  - plugin: line_of_sight\n", 200},
  };
}

// What the world is made of, shared by every lane: one StateDatabase moved by the bench.
struct Setup {
  std::size_t n = 0;
  double side = 0;
  WorldConfig world;  // without COMMUNICATION
  std::unique_ptr<StateDatabase> database;
  std::unique_ptr<AgentDirectory> directory;
  TopicDirectory topics;
  std::uint32_t topic = 0;
  PluginLoader* plugins = nullptr;
};

// How many steps after sending a message the bench waits before it routes the message's
// directed twin: every delay of the stages measured here is well below (at most 0.06 s).
constexpr std::uint64_t lag = 20;

// One router with its own chain and mailboxes, and what it was timed at.
struct Lane {
  std::unique_ptr<WorldConfig> world;  // the router keeps a pointer to it
  std::unique_ptr<MessageRouter> router;
  std::vector<Mailbox> mailboxes;
  // Per step sent (modulo 2 lag), per sender: to whom that step's message was delivered so far.
  std::vector<std::vector<std::vector<AgentId>>> delivered;
  std::vector<double> seconds;  // per timed step: in route()
  std::uint64_t messages = 0, pairs0 = 0;  // messages routed while timed; pairs() when timing started

  Lane(Setup& s, const std::string& communication, std::size_t wall_count)
      : mailboxes(s.n), delivered(2 * lag, std::vector<std::vector<AgentId>>(s.n)) {
    // The chain and obstacles parsed from a one-agent world, then put into a copy of the big
    // one: parsing 10,000 agents for every lane would take longer than measuring.
    const std::string text = fmt::format("\nWORLD:\n  TIME_STEP: 0.01\n  SEED: 1\n{}\n  AGENTS:\n  - agent: b\n    BEHAVIOR: unicycle\n"
                                         "    INITIAL: {{x: 0, y: 0, theta: 0}}\n  COMMUNICATION:\n{}{}",
                                         behaviors, communication, bench::random_walls(wall_count, s.side));
    const WorldConfig small = parse_world(text, "channels.yaml", {});
    world = std::make_unique<WorldConfig>(s.world);
    world->communication = small.communication;
    world->obstacles = small.obstacles;
    router = std::make_unique<MessageRouter>(*world, *s.database, *s.directory, s.topics, ChannelChains(*world, *s.plugins));
  }

  // (message, receiver) pairs the chain was offered so far (delivered, dropped or in flight).
  std::uint64_t pairs() const {
    const MessageStats& m = router->stats();
    return m.delivered + m.dropped + m.in_flight;
  }
  std::vector<std::vector<AgentId>>& sent_at_step(std::uint64_t k) { return delivered[k % (2 * lag)]; }
  // Routes the outboxes of step k (timed when `timed`), then, as the engine does before the
  // next control step, delivers what is due at k + 1 and notes who received what.
  void route(const StateDatabase& db, std::uint64_t k, bool timed) {
    std::size_t sending = 0;
    for (const Mailbox& m : mailboxes) sending += m.outbox.size();
    const auto start = Clock::now();
    router->route(mailboxes, db, k, static_cast<double>(k) * 0.01);
    if (timed) {
      seconds.push_back(since(start));
      messages += sending;
    }
    router->deliver(mailboxes, k + 1, static_cast<double>(k + 1) * 0.01);
    for (AgentId r = 0; r < mailboxes.size(); ++r)
      for (const IncomingMessage& m : mailboxes[r].inbox.messages)
        sent_at_step(static_cast<std::uint64_t>(std::llround(m.sent_at / 0.01)))[m.sender].push_back(r);
  }
};

const std::uint64_t type_hash = 0x0123456789abcdefull;

void broadcast(Lane& lane, const Setup& s, std::span<const AgentId> senders) {
  for (AgentId i : senders) {
    OutgoingMessage& m = lane.mailboxes[i].outbox.add();
    m.topic = s.topic;
    m.type_hash = type_hash;
    m.broadcast = true;
    m.bytes.assign(41, 0x5a);
  }
}
// The messages `from` routed at step j, each directed to whom `from` delivered it (then forgotten).
void directed_twin(Lane& lane, Lane& from, const Setup& s, std::span<const AgentId> senders, std::uint64_t j) {
  std::vector<std::vector<AgentId>>& to = from.sent_at_step(j);
  for (AgentId i : senders) {
    OutgoingMessage& m = lane.mailboxes[i].outbox.add();
    m.topic = s.topic;
    m.type_hash = type_hash;
    m.broadcast = false;
    m.to.assign(to[i].begin(), to[i].end());
    m.bytes.assign(41, 0x5a);
  }
  for (auto& r : to) r.clear();
}

// Slow circles (v 1 m/s, w 0.1 rad/s), one Euler step of 0.01 s.
void move(StateDatabase& db, std::uint64_t step) {
  for (std::size_t i = 0; i < db.size(); ++i) {
    const std::span<double> x = db.state(i);
    x[0] += 0.01 * std::cos(x[2]);
    x[1] += 0.01 * std::sin(x[2]);
    x[2] += 0.001;
  }
  db.set_clock(step + 1, static_cast<double>(step + 1) * 0.01);
}

// Who sends at step k: the block of ids a beacon with offset 0.1*i/N sends in.
void senders_of(std::uint64_t k, std::size_t n, std::vector<AgentId>& out) {
  out.clear();
  for (AgentId i = 0; i < n; ++i)
    if (i * 10 / n == k % 10) out.push_back(i);
}

struct Result {
  double ns_per_message = 0;
  double ns_per_pair = 0;
  double delivered = 0;       // fraction of the pairs offered
  double pairs_per_message = 0;
  double us_per_step = 0;     // route() of lane A, median step
};

// One case: `stage` alone, or after range when `after_range`. Lane A and (after range) R
// route the broadcasts of step k; their directed twins route the same messages `lag` steps
// later, when everything A or R scheduled for them has been delivered.
Result measure(Setup& s, const Stage& stage, bool after_range, double seconds) {
  const std::string range = "  - plugin: range\n";
  const std::string ideal = "  - plugin: ideal\n";
  Lane a(s, (after_range ? range : "") + stage.items, stage.walls), b(s, ideal, 0);
  std::unique_ptr<Lane> r, br;
  if (after_range) {
    r = std::make_unique<Lane>(s, range, 0);
    br = std::make_unique<Lane>(s, ideal, 0);
  }
  constexpr std::uint64_t warm_up = 20;  // steps: two broadcast periods
  std::vector<AgentId> senders, twin_senders;
  std::uint64_t steps = 0;
  const auto start = Clock::now();
  for (std::uint64_t k = 0;; ++k) {
    const bool timed = k >= warm_up, twin_timed = k >= warm_up + lag;
    if (k == warm_up)
      for (Lane* lane : {&a, r.get()})
        if (lane) lane->pairs0 = lane->pairs();
    if (k == warm_up + lag)
      for (Lane* lane : {&b, br.get()})
        if (lane) lane->pairs0 = lane->pairs();
    if (steps >= 2 * lag && since(start) > seconds) break;
    move(*s.database, k);
    senders_of(k, s.n, senders);
    if (k >= lag) senders_of(k - lag, s.n, twin_senders);
    auto pair = [&](Lane& chain, Lane& twin) {
      broadcast(chain, s, senders);
      chain.route(*s.database, k, timed);
      if (k < lag) return;
      directed_twin(twin, chain, s, twin_senders, k - lag);
      twin.route(*s.database, k, twin_timed);
    };
    // Alternately first, so that neither pair always finds the states fresh in the cache.
    if (r && k % 2) pair(*r, *br);
    pair(a, b);
    if (r && k % 2 == 0) pair(*r, *br);
    if (timed) ++steps;
  }
  // Pairs offered and scheduled per message, from the timed part of each lane.
  auto per_message = [](const Lane& l) { return static_cast<double>(l.pairs() - l.pairs0) / static_cast<double>(l.messages); };
  // The median step, robust against the steps another process preempted (every step sends
  // the same number of messages).
  auto ns = [](const Lane& l) {
    std::vector<double> v = l.seconds;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2] * 1e9 * static_cast<double>(l.seconds.size()) / static_cast<double>(l.messages);
  };
  const double cost = (ns(a) - ns(b)) - (r ? ns(*r) - ns(*br) : 0.0);
  const double offered = r ? per_message(*r) : static_cast<double>(s.n - 1);
  Result out;
  out.ns_per_message = cost;
  out.ns_per_pair = offered > 0 ? cost / offered : 0;
  out.delivered = offered > 0 ? per_message(b) / offered : 0;
  out.pairs_per_message = offered;
  out.us_per_step = ns(a) * static_cast<double>(a.messages) / static_cast<double>(a.seconds.size()) * 1e-3;
  return out;
}

// Every run's figures per case, in the order first printed.
struct Table {
  std::vector<std::string> order;
  std::map<std::string, std::vector<Result>> results;
  void add(const std::string& name, const Result& r) {
    if (!results.count(name)) order.push_back(name);
    results[name].push_back(r);
  }
};

std::string line(const std::string& name, const Result& r) {
  return fmt::format("{}: {:.1f} ns per pair, {:.0f} ns per message ({:.1f} pairs offered per message, {:.1f}% delivered); "
                     "route() {:.0f} us per step",
                     name, r.ns_per_pair, r.ns_per_message, r.pairs_per_message, 100 * r.delivered, r.us_per_step);
}

std::string median_range(std::vector<double> v, const char* f) {
  const double m = bench::sorted_median(v);
  if (v.size() == 1) return fmt::format(fmt::runtime(f), m);
  return fmt::format(fmt::runtime(f), m) + " (" + fmt::format(fmt::runtime(f), v.front()) + " to " + fmt::format(fmt::runtime(f), v.back()) + ")";
}

void make_setup(Setup& s, std::size_t n, double side, PluginLoader& plugins) {
  s.n = n;
  s.side = side;
  s.world = parse_world(agents_world(n, side), "channels.yaml", {});
  s.database = std::make_unique<StateDatabase>(s.world);
  s.directory = std::make_unique<AgentDirectory>(s.world.sender_names);
  s.topic = s.topics.intern("beacon");
  s.plugins = &plugins;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 1.0;
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const std::string only = argc > 3 ? argv[3] : "";
  const bool wait = std::getenv("BENCH_WAIT_IDLE") && std::string(std::getenv("BENCH_WAIT_IDLE")) == "1";
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  Setup alone, ranged;
  make_setup(alone, 1000, 1000 * std::sqrt(0.1), plugins);
  make_setup(ranged, 10000, 1000, plugins);
  struct Case {
    std::string name;
    Setup* setup;
    Stage stage;
    bool after_range;
  };
  std::vector<Case> cases;
  const Stage range{"range", "  - plugin: range\n"};
  cases.push_back({"alone N=1000: range", &alone, range, false});
  for (const Stage& st : stages()) cases.push_back({"alone N=1000: " + st.label, &alone, st, false});
  cases.push_back({"N=10000: range", &ranged, range, false});
  for (const Stage& st : stages()) cases.push_back({"N=10000, after range: " + st.label, &ranged, st, true});
  const auto wanted = [&](const Case& c) {
    if (only.empty() || only == "all") return true;
    if (only == "alone") return c.setup == &alone;
    if (only == "range") return c.setup == &ranged;
    return c.name.find(only) != std::string::npos;
  };

  Table table;
  for (int run = 1; run <= runs; ++run) {
    if (wait) bench::wait_idle("bench_channels");
    if (runs > 1) fmt::print("run {}\n", run);
    for (const Case& c : cases) {
      if (!wanted(c)) continue;
      const Result r = measure(*c.setup, c.stage, c.after_range, seconds);
      table.add(c.name, r);
      fmt::print("{}\n", line(c.name, r));
      std::fflush(stdout);
    }
  }
  if (runs > 1) {
    fmt::print("\nmedians over {} runs (min to max):\n", runs);
    for (const std::string& name : table.order) {
      const std::vector<Result>& rs = table.results[name];
      auto pick = [&](double Result::*field) {
        std::vector<double> v;
        for (const Result& r : rs) v.push_back(r.*field);
        return v;
      };
      fmt::print("{}: {} ns per pair, {} ns per message; {} pairs offered per message, {}% delivered; route() {} us per step\n", name,
                 median_range(pick(&Result::ns_per_pair), "{:.1f}"), median_range(pick(&Result::ns_per_message), "{:.0f}"),
                 median_range(pick(&Result::pairs_per_message), "{:.1f}"),
                 median_range([&] {
                   auto v = pick(&Result::delivered);
                   for (double& x : v) x *= 100;
                   return v;
                 }(), "{:.1f}"),
                 median_range(pick(&Result::us_per_step), "{:.0f}"));
    }
  }
}

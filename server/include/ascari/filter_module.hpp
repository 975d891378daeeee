// The channel-plugin API: the paper's filterModule. A channel stage models one property of
// the inter-agent communication channel (range, loss, delay, bandwidth, ...). Stages form a
// chain (the config's COMMUNICATION list); each sees only what the stages before it let
// through.
//
// In its simplest form a stage implements updateFilter(): from all agents' states, restrict
// who may hear whom this step. For more control it overrides receive() (once per message,
// when the message enters the stage) and forward() (once per message and receiver that got
// this far), which see the message's bytes, size and metadata and may drop or delay it —
// delays reorder messages, bandwidth limits become queueing delays and drops. updateFilter()
// sees only states. Export a stage with ASCARI_PLUGIN(Class) and a static describe().
#pragma once

#include <ascari/link_random.hpp>
#include <ascari/message_info.hpp>
#include <ascari/plugin.hpp>
#include <ascari/value.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ascari {

// One agent as a channel sees it.
struct AgentView {
  const std::string* name = nullptr;
  std::span<const double> state;
  const std::vector<std::string>* state_names = nullptr;
  double x = std::numeric_limits<double>::quiet_NaN();  // the states named x and y, NaN when absent
  double y = std::numeric_limits<double>::quiet_NaN();
  double radius = std::numeric_limits<double>::infinity();  // COMMUNICATION_AREA circle(R); the same at every step of a run
  const Parameters* parameters = nullptr;                   // the agent's entry in the config
};

// One straight piece of a static obstacle (the world's OBSTACLES: polygon edges and walls).
struct Wall {
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;
};

// An agent's position as channels see it: AgentView's x and y.
struct Position {
  double x = std::numeric_limits<double>::quiet_NaN(), y = std::numeric_limits<double>::quiet_NaN();
};

// A read-only snapshot of the world for channels. Its spans stay valid until the stage's next
// updateFilter(), so a stage may keep them for receive() and forward().
struct AgentStates {
  double time = 0;
  std::uint64_t step = 0;
  std::span<const AgentView> agents;
  // The agents that send this step, ascending: only their rows of the FilterTable are read,
  // so a stage may skip everyone else.
  std::span<const AgentId> senders;
  std::span<const Wall> walls;  // static: the same at every step
  // How many threads may call FilterModule::updateRows() at once this step (its `worker` is
  // below this): a stage sizes its scratch per worker from it in updateFilter().
  unsigned workers = 1;
  // Every agent's x and y again, packed (agents[i].x and .y are positions[i]): 16 bytes per
  // agent instead of a 72-byte view, for a stage that reads everyone's position at every step.
  std::span<const Position> positions;
};

// Who may hear whom this step, per sender: everyone (the default) or a sorted list. A stage
// gets the table as the stages before it left it and may only take receivers away.
//
// The router gives each stage its own table, which starts from the previous stage's without
// copying it (start_from): a row is read from the tables before until this one restricts it,
// so a stage that restricts nobody (one that decides in forward()) costs nothing here.
class FilterTable {
public:
  FilterTable() = default;
  // A copy is assign(): it does not depend on the tables `other` reads from.
  FilterTable(const FilterTable& other) { assign(other); }
  FilterTable& operator=(const FilterTable& other) {
    if (this != &other) assign(other);
    return *this;
  }
  FilterTable(FilterTable&&) = default;
  FilterTable& operator=(FilterTable&&) = default;

  // Everyone hears everyone. Only the rows restricted since the last reset are touched: a
  // step's senders are a small part of a large world.
  void reset(std::size_t agents) {
    before_ = nullptr;
    if (agents != restricted_.size()) {
      restricted_.assign(agents, 0);
      receivers_.resize(agents);
      for (auto& r : receivers_) r.clear();
      touched_.clear();
      return;
    }
    for (AgentId s : touched_) {
      restricted_[s] = 0;
      receivers_[s].clear();
    }
    touched_.clear();
  }
  // Becomes what `before` lets through, reading its rows (and those it reads) until this table
  // restricts them: they must stay as they are while this table is used.
  void start_from(const FilterTable& before) {
    reset(before.size());
    before_ = &before;
  }
  // Becomes a copy of `other` that reads nothing from other tables, touching only the rows
  // either has restricted.
  void assign(const FilterTable& other) {
    reset(other.size());
    for (const FilterTable* t = &other; t; t = t->before_)
      for (AgentId s : t->touched_)
        if (!restricted_[s]) own(s, t->receivers_[s]);  // the latest table's row is the row
  }
  std::size_t size() const { return restricted_.size(); }
  bool hears_everyone(AgentId sender) const { return holder(sender) == nullptr; }
  // The receivers of a sender that does not reach everyone, sorted.
  std::span<const AgentId> receivers(AgentId sender) const {
    const FilterTable* t = holder(sender);
    return t ? std::span<const AgentId>(t->receivers_[sender]) : std::span<const AgentId>();
  }
  bool allows(AgentId sender, AgentId receiver) const {
    const FilterTable* t = holder(sender);
    if (!t) return true;
    const std::vector<AgentId>& r = t->receivers_[sender];
    return std::binary_search(r.begin(), r.end(), receiver);
  }
  // Restricts a sender to these receivers (intersected with what it had); `sorted` ascending.
  void restrict_to(AgentId sender, std::span<const AgentId> sorted) {
    if (hears_everyone(sender)) {
      own(sender, sorted);
      return;
    }
    keep_if(sender, [sorted](AgentId a) { return std::binary_search(sorted.begin(), sorted.end(), a); });
  }
  // Keeps the receivers for which keep(receiver) is true; needs the sender restricted first.
  template <class Keep>
  void keep_if(AgentId sender, Keep&& keep) {
    std::vector<AgentId>& r = receivers_[sender];
    if (restricted_[sender]) {
      std::size_t kept = 0;
      for (AgentId a : r)
        if (keep(a)) r[kept++] = a;
      r.resize(kept);
      return;
    }
    const FilterTable* t = holder(sender);
    if (!t) return;  // not restricted: nothing to keep from
    own(sender, {});
    for (AgentId a : t->receivers_[sender])
      if (keep(a)) r.push_back(a);
  }

private:
  friend class MessageRouter;
  // While the server has stages' updateRows() restrict rows on several threads at once, own()
  // marks rows held (2) without adding to touched_, which only the server's thread does after.
  void share_rows() { sharing_ = true; }
  void end_sharing(std::span<const AgentId> senders) {
    sharing_ = false;
    for (AgentId s : senders)
      if (restricted_[s] == 2) {
        restricted_[s] = 1;
        touched_.push_back(s);
      }
  }
  // The table whose row of `sender` counts: this one or one before; null when it reaches everyone.
  const FilterTable* holder(AgentId sender) const {
    const FilterTable* t = this;
    while (t && !t->restricted_[sender]) t = t->before_;
    return t;
  }
  void own(AgentId sender, std::span<const AgentId> receivers) {
    receivers_[sender].assign(receivers.begin(), receivers.end());
    if (sharing_) {
      restricted_[sender] = 2;
      return;
    }
    restricted_[sender] = 1;
    touched_.push_back(sender);
  }

  std::vector<std::uint8_t> restricted_;  // per sender: not 0 when this table holds its row
  std::vector<std::vector<AgentId>> receivers_;
  std::vector<AgentId> touched_;  // the senders whose restricted_ is 1
  const FilterTable* before_ = nullptr;  // where the other rows are read; null: they reach everyone
  bool sharing_ = false;
};

// What a stage decides for a message (in receive) or a message and one receiver (in forward).
//
// Besides dropping and delaying, stages pass a signal along the chain, per message and
// receiver: an attenuation in dB that stages add to (line_of_sight's wall_loss: obstacles
// that weaken rather than block), and a received signal strength in dBm that a stage computes
// (radio: from its link budget minus the attenuation so far) and that the receiver reads with
// the message (Message<T>::rssi). A stage sees what the stages before it did, so order
// matters: attenuating stages before radio. In receive() an attenuation or an RSSI applies to
// every receiver of the message; rssi() reads NaN there (it is a receiver's).
class Verdict {
public:
  // `reason` need only be valid during the call (it is copied).
  void drop(std::string_view reason) {
    dropped_ = true;
    reason_ = reason;
  }
  void delay(double seconds) { delay_ += seconds; }
  void attenuate(double db) { attenuation_ += db; }
  void set_rssi(double dbm) { rssi_ = dbm; }
  bool dropped() const { return dropped_; }
  std::string_view reason() const { return reason_; }
  double delay() const { return delay_; }              // seconds added so far along the chain
  double attenuation() const { return attenuation_; }  // dB added so far along the chain
  double rssi() const { return rssi_; }                // dBm as the last stage that set it said; NaN before

  void reset(double delay_so_far, double attenuation_so_far = 0, double rssi = std::numeric_limits<double>::quiet_NaN()) {
    dropped_ = false;
    reason_ = {};
    delay_ = delay_so_far;
    attenuation_ = attenuation_so_far;
    rssi_ = rssi;
  }

private:
  bool dropped_ = false;
  std::string_view reason_;
  double delay_ = 0;
  double attenuation_ = 0;
  double rssi_ = std::numeric_limits<double>::quiet_NaN();
};

// A change of another stage's parameters, asked for by a stage (the bundled `schedule` does):
// for the messages sent at `at` seconds or later, the stage of plugin `stage` in the same chain
// takes `parameters` in place of the values it had. The chain checks every change when it
// loads (the stage exists, declares those parameters, accepts the values), so that a bad one
// is an error at its place in the config, not in the middle of a run.
struct ParameterChange {
  double at = 0;
  std::string stage;
  Parameters parameters;
};

struct ChannelSetup {
  Parameters parameters;  // the stage's entry in COMMUNICATION, `plugin` and `name` excepted
  std::uint64_t seed = 0;  // this stage's own, derived from the world's SEED and its place in the chain
  double time_step = 0;
  std::size_t agents = 0;
};

class FilterModule {
public:
  using PluginBase = FilterModule;
  static constexpr PluginKind plugin_kind = PluginKind::channel;

  virtual ~FilterModule() = default;
  // Once, before the first step: read and check parameters (throw ParameterError via
  // Value::fail for a bad one, so the error names its place in the config).
  virtual void init(const ChannelSetup& /*setup*/) {}
  // Once, after every stage's init(): the changes this stage asks of other stages.
  virtual std::vector<ParameterChange> parameter_changes() const { return {}; }
  // Between steps, when a change asked for this stage comes due: take the parameters in
  // `changed` (only those; keep the others, and keep random streams and queues as they are).
  // Fail like init() for a bad value. By default a stage's parameters cannot change.
  virtual void change(const Parameters& /*changed*/) { throw std::runtime_error("its parameters cannot change during a run"); }
  // Before messages are routed in a step: restrict `table` from the agents' states.
  virtual void updateFilter(const AgentStates& /*states*/, FilterTable& /*table*/) {}
  // For a stage whose rows are each its sender's own (a sender's row depends only on the states
  // and on the row the stages before left for that sender): the per-sender part of restricting
  // the table, which the server spreads over its threads. After updateFilter() (which then does
  // only what every row needs, such as an index of the positions), the server calls it for parts
  // of states.senders in turn, on several threads at once: it may restrict only the rows of
  // `senders`, and must touch nothing another worker's call would, except to read. `worker`
  // (below states.workers) tells the calls of one thread apart, for scratch kept per worker.
  // Called only when rows_per_sender() says so.
  virtual void updateRows(const AgentStates& /*states*/, std::span<const AgentId> /*senders*/, unsigned /*worker*/,
                          FilterTable& /*table*/) {}
  virtual bool rows_per_sender() const { return false; }
  // Once per message entering this stage.
  virtual void receive(const MessageInfo& /*message*/, Verdict& /*verdict*/) {}
  // Once per message and receiver reaching this stage.
  virtual void forward(const MessageInfo& /*message*/, AgentId /*receiver*/, Verdict& /*verdict*/) {}
  // Whether receive() and forward() may be called on several threads at once for messages of
  // different senders (one sender's messages still come one after the other, in order, on one
  // thread at a time). Say so only when those calls touch nothing that another sender's would:
  // read-only state, LinkRandom's draws, per-sender rows made before the step.
  // When every stage of a chain says so, the server spreads a step's senders over its threads;
  // the results are the same whatever the thread count. Asked at every step, after change().
  virtual bool concurrent_senders() const { return false; }
};

}  // namespace ascari

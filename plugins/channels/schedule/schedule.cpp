// schedule: conditions that change with time, from the config. Each event holds from `from`
// (seconds, default 0) until `until` (default: the end of the run) and is one of:
//
//   cut:  [GROUP, GROUP, ...]  a partition: no agent of one group hears an agent of another
//                              (agents in no group are not affected). A GROUP is a list of
//                              agent names, where 'r_*' stands for every name starting r_.
//                              Like being out of range: a broadcast simply does not reach across
//                              (not a drop); a message sent to an agent across is dropped by this
//                              stage ("filtered").
//   loss: P                    every (message, receiver) pair is lost with probability P
//                              ("scheduled loss"), on top of whatever else the chain does.
//   set: {STAGE: {NAME: VALUE, ...}, ...}
//                              from `from` on, the stage of plugin STAGE in the same chain
//                              takes these parameters (no `until`: a later `set` restores).
//                              Checked at load: the stage, its parameter names and values.
//
// Example: a partition between two teams from t = 10 s to 20 s, a lossier channel from 30 s,
// and the drop stage's probability raised from 0.1 to 0.5 between 40 s and 60 s:
//   COMMUNICATION:
//   - plugin: range
//   - plugin: drop
//     probability: 0.1
//   - plugin: schedule
//     events:
//     - {from: 10, until: 20, cut: [['a_*'], ['b_*']]}
//     - {from: 30, loss: 0.5}
//     - {from: 40, set: {drop: {probability: 0.5}}}
//     - {from: 60, set: {drop: {probability: 0.1}}}
//
// Times are compared with the step's time for cuts and the message's sending time for losses
// and parameter changes.
// Reproducibility: for each loss event that holds, the message's draw on the link for that event
// (the k-th event's is LinkRandom's k-th), with this stage's seed.
#include <ascari/filter_module.hpp>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

namespace {

struct Event {
  double from = 0;
  double until = std::numeric_limits<double>::infinity();
  std::vector<std::vector<std::string>> groups;  // cut: the partition's groups of name patterns
  double loss = 0;                               // loss: the probability
  bool holds(double t) const { return t >= from && t < until; }
};

bool matches(const std::string& pattern, const std::string& name) {
  if (!pattern.empty() && pattern.back() == '*') return name.starts_with(std::string_view(pattern).substr(0, pattern.size() - 1));
  return pattern == name;
}

class Schedule : public ascari::FilterModule {
public:
  static ascari::PluginDescription describe() {
    return {"schedule",
            "1.0",
            "Time-varying conditions: partitions (cut between groups of agents) and extra loss over given time "
            "windows, and changes of other stages' parameters, from a list of events.",
            {{"events", "[]",
              "list of {from: S, until: S, cut: [[names...], [names...]]}, {from: S, until: S, loss: P} or "
              "{from: S, set: {STAGE: {PARAMETER: VALUE}}}; a name ending in * matches every name with that beginning"}}};
  }

  void init(const ascari::ChannelSetup& setup) override {
    random_ = ascari::LinkRandom(setup.seed);
    const ascari::Value* events = setup.parameters.find("events");
    if (!events) return;
    for (const ascari::Value& item : events->as_list()) {
      if (const ascari::Value* set = item.is_map() ? item.find("set") : nullptr) {
        read_changes(item, *set);
      } else {
        events_.push_back(event(item));
      }
    }
    partitions_.resize(events_.size());
  }

  std::vector<ascari::ParameterChange> parameter_changes() const override { return changes_; }

  void updateFilter(const ascari::AgentStates& states, ascari::FilterTable& table) override {
    for (std::size_t k = 0; k < events_.size(); ++k) {
      const Event& e = events_[k];
      if (e.groups.empty() || !e.holds(states.time)) continue;
      const Partition& p = partition(k, states.agents);
      for (ascari::AgentId s : states.senders) {
        const int g = p.group[s];
        if (g < 0) continue;
        if (table.hears_everyone(s)) {
          table.restrict_to(s, p.hearing[static_cast<std::size_t>(g)]);
        } else {
          table.keep_if(s, [&](ascari::AgentId r) { return p.group[r] < 0 || p.group[r] == g; });
        }
      }
    }
  }

  // forward() only reads the events, and LinkRandom keeps nothing between draws.
  bool concurrent_senders() const override { return true; }
  void forward(const ascari::MessageInfo& message, ascari::AgentId receiver, ascari::Verdict& verdict) override {
    for (std::size_t k = 0; k < events_.size(); ++k) {
      const Event& e = events_[k];
      if (e.groups.empty() && e.holds(message.sent_at) && random_.uniform(message, receiver, static_cast<std::uint32_t>(k)) < e.loss) {
        verdict.drop("scheduled loss");
        return;
      }
    }
  }

private:
  // An event's `from` or `until`.
  static double seconds(const ascari::Value::Entry& entry) {
    if (!entry.value.is_number() || !(entry.value.as_number() >= 0)) entry.value.fail(entry.key + ": expected a time in seconds >= 0");
    return entry.value.as_number();
  }

  // {from: S, set: {STAGE: {NAME: VALUE}, ...}}: one change per stage named.
  void read_changes(const ascari::Value& item, const ascari::Value& set) {
    double from = 0;
    for (const ascari::Value::Entry& entry : item.as_map()) {
      if (entry.key == "from") {
        from = seconds(entry);
      } else if (entry.key == "until") {
        entry.value.fail("until: a set holds until a later event sets the parameters again; give one such as {from: 60, set: ...}");
      } else if (entry.key != "set") {
        entry.value.fail("events: unknown key '" + entry.key + "' beside set (known: from, set)");
      }
    }
    if (!set.is_map() || set.as_map().empty())
      set.fail("set: expected the stages to change and their parameters, e.g. {drop: {probability: 0.5}}");
    for (const ascari::Value::Entry& stage : set.as_map()) {
      if (!stage.value.is_map() || stage.value.as_map().empty())
        stage.value.fail("set: " + stage.key + ": expected that stage's parameters and their new values, e.g. {probability: 0.5}");
      changes_.push_back({from, stage.key, ascari::Parameters(stage.value, "channel '" + stage.key + "'")});
    }
  }

  static Event event(const ascari::Value& item) {
    if (!item.is_map()) item.fail("events: expected a map such as {from: 10, until: 20, cut: [[a], [b]]} or {from: 30, loss: 0.5}");
    Event e;
    for (const ascari::Value::Entry& entry : item.as_map()) {
      const ascari::Value& v = entry.value;
      if (entry.key == "from" || entry.key == "until") {
        (entry.key == "from" ? e.from : e.until) = seconds(entry);
      } else if (entry.key == "loss") {
        if (!v.is_number() || !(v.as_number() >= 0 && v.as_number() <= 1)) v.fail("loss: expected a probability between 0 and 1");
        e.loss = v.as_number();
      } else if (entry.key == "cut") {
        if (!v.is_list() || v.as_list().size() < 2) v.fail("cut: expected a list of at least two groups of agent names, e.g. [[a, b], [c]]");
        for (const ascari::Value& group : v.as_list()) e.groups.push_back(group.as<std::vector<std::string>>());
      } else {
        v.fail("events: unknown key '" + entry.key + "' (known: from, until, cut, loss, set)");
      }
    }
    if (e.groups.empty() == !item.find("loss")) item.fail("events: each event needs exactly one of cut, loss and set");
    if (!(e.until > e.from)) item.fail("events: until must come after from");
    return e;
  }

  // Who is in which group of a cut, worked out once: names do not change during a run.
  struct Partition {
    std::vector<int> group;                          // per agent: its first matching group, or -1
    std::vector<std::vector<ascari::AgentId>> hearing;  // per group: its agents and those in no group, sorted
  };
  const Partition& partition(std::size_t event, std::span<const ascari::AgentView> agents) {
    Partition& p = partitions_[event];
    if (p.group.size() == agents.size()) return p;
    const Event& e = events_[event];
    p.group.assign(agents.size(), -1);
    for (std::size_t a = 0; a < agents.size(); ++a)
      for (std::size_t g = 0; g < e.groups.size() && p.group[a] < 0; ++g)
        if (std::any_of(e.groups[g].begin(), e.groups[g].end(), [&](const std::string& pattern) { return matches(pattern, *agents[a].name); }))
          p.group[a] = static_cast<int>(g);
    p.hearing.assign(e.groups.size(), {});
    for (std::size_t g = 0; g < e.groups.size(); ++g)
      for (ascari::AgentId a = 0; a < agents.size(); ++a)
        if (p.group[a] < 0 || p.group[a] == static_cast<int>(g)) p.hearing[g].push_back(a);
    return p;
  }

  std::vector<Event> events_;
  std::vector<Partition> partitions_;  // per event
  std::vector<ascari::ParameterChange> changes_;
  ascari::LinkRandom random_;
};

}  // namespace

ASCARI_PLUGIN(Schedule)

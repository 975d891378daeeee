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
//
// Example: a partition between two teams from t = 10 s to 20 s, and a lossier channel from 30 s:
//   COMMUNICATION:
//   - plugin: range
//   - plugin: schedule
//     events:
//     - {from: 10, until: 20, cut: [['a_*'], ['b_*']]}
//     - {from: 30, loss: 0.5}
//
// Times are compared with the step's time for cuts and the message's sending time for losses.
// Reproducibility: one draw per pair from ascari::LinkRandom whenever a loss event holds.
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
            "windows, from a list of events.",
            {{"events", "[]",
              "list of {from: S, until: S, cut: [[names...], [names...]]} or {from: S, until: S, loss: P}; a name "
              "ending in * matches every name with that beginning"}}};
  }

  void init(const ascari::ChannelSetup& setup) override {
    random_ = ascari::LinkRandom(setup.seed);
    const ascari::Value* events = setup.parameters.find("events");
    if (!events) return;
    for (const ascari::Value& item : events->as_list()) events_.push_back(event(item));
    partitions_.resize(events_.size());
  }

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

  void forward(const ascari::MessageInfo& message, ascari::AgentId receiver, ascari::Verdict& verdict) override {
    for (const Event& e : events_)
      if (e.groups.empty() && e.holds(message.sent_at) && random_.uniform(message.sender, receiver) < e.loss) {
        verdict.drop("scheduled loss");
        return;
      }
  }

private:
  static Event event(const ascari::Value& item) {
    if (!item.is_map()) item.fail("events: expected a map such as {from: 10, until: 20, cut: [[a], [b]]} or {from: 30, loss: 0.5}");
    Event e;
    for (const ascari::Value::Entry& entry : item.as_map()) {
      const ascari::Value& v = entry.value;
      if (entry.key == "from" || entry.key == "until") {
        if (!v.is_number() || !(v.as_number() >= 0)) v.fail(entry.key + ": expected a time in seconds >= 0");
        (entry.key == "from" ? e.from : e.until) = v.as_number();
      } else if (entry.key == "loss") {
        if (!v.is_number() || !(v.as_number() >= 0 && v.as_number() <= 1)) v.fail("loss: expected a probability between 0 and 1");
        e.loss = v.as_number();
      } else if (entry.key == "cut") {
        if (!v.is_list() || v.as_list().size() < 2) v.fail("cut: expected a list of at least two groups of agent names, e.g. [[a, b], [c]]");
        for (const ascari::Value& group : v.as_list()) e.groups.push_back(group.as<std::vector<std::string>>());
      } else {
        v.fail("events: unknown key '" + entry.key + "' (known: from, until, cut, loss)");
      }
    }
    if (e.groups.empty() == !item.find("loss")) item.fail("events: each event needs exactly one of cut and loss");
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
  ascari::LinkRandom random_;
};

}  // namespace

ASCARI_PLUGIN(Schedule)

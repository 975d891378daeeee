// beacon: broadcasts its pose and a counter every `period` seconds and counts what it hears.
// The reference control law for testing channels and for benchmarks: cheap per step, and
// everything it needs is allocated in init().
//
// Parameters:
//   period   0.1       seconds between two broadcasts (> 0); the first goes out at `offset`.
//                      A period shorter than the control period sends once per control step.
//   offset   0         time (s, >= 0) of the first broadcast, e.g. 'i*0.01' with COUNT to
//                      spread a crowd's broadcasts over the steps of a period
//   topic    "beacon"  topic of the broadcasts (BeaconMessage below)
//   payload  0         bytes of padding added to each message (for bandwidth tests)
//   v, w     0         constant commands v and w (the behaviour must have them when non-zero)
//
// Example:
//   - agent: b
//     COUNT: 100
//     BEHAVIOR: unicycle
//     CONTROLLER: beacon
//     COMMUNICATION_AREA: circle(10)
//     INITIAL: {x: 'i*2', y: 0, theta: 0}
//     period: 0.1
//
// The message carries x, y and theta (NaN for a state the behaviour does not have) and the
// sender's counter (0 for its first broadcast). What it hears is counted: messages, distinct
// senders, and messages whose counter skipped a value (lost or reordered before them). When
// the behaviour has control commands of these names, the counters are written there at every
// control step, so that tests and records can see them: beacon_sent, beacon_heard,
// beacon_heard_from, beacon_gaps. The counts are also metrics of the run (beacons_sent,
// beacons_heard, beacon_gaps in --stats). Between its broadcasts it idles
// (ControlStep::idle_until): it runs only when a message comes or the next broadcast is due.
#include <ascari/periodic.hpp>
#include <ascari/transceiver.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace {

struct BeaconMessage {
  double x = 0, y = 0, theta = 0;
  std::uint64_t counter = 0;
  std::vector<std::uint8_t> padding;
  template <class Archive>
  void serialize(Archive& a) {
    a(x, y, theta, counter, padding);
  }
};

struct BeaconParameters {
  double period = 0.1;
  double offset = 0.0;
  std::string topic = "beacon";
  std::size_t payload = 0;
  double v = 0, w = 0;
};

// Aligned to a cache line, its fields read at every step first: with 10,000 agents each line
// of an agent's objects is a cache miss at each step, and these fit in the three the engine
// asks for ahead.
class alignas(64) Beacon : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() {
    const BeaconParameters d;
    return {"beacon",
            "1.0",
            "Broadcasts its pose (x, y, theta) and a counter every `period` seconds on `topic` and counts what it "
            "hears (into commands beacon_sent, beacon_heard, beacon_heard_from, beacon_gaps when it has them).",
            {{"period", ascari::Value::format_number(d.period), "seconds between broadcasts (> 0)"},
             {"offset", ascari::Value::format_number(d.offset), "time of the first broadcast (s, >= 0)"},
             {"topic", d.topic, "topic of the broadcasts"},
             {"payload", std::to_string(d.payload), "bytes of padding in each message"},
             {"v", ascari::Value::format_number(d.v), "constant command v"},
             {"w", ascari::Value::format_number(d.w), "constant command w"}}};
  }

  void init(ascari::AgentSetup& agent) override {
    const ascari::Parameters& p = agent.parameters();
    BeaconParameters parameters;
    parameters.period = p.get("period", parameters.period);
    if (!(parameters.period > 0) || !std::isfinite(parameters.period))
      p.find("period")->fail("period must be a number of seconds > 0, got " + ascari::Value::format_number(parameters.period));
    parameters.offset = p.get("offset", parameters.offset);
    if (!(parameters.offset >= 0) || !std::isfinite(parameters.offset))
      p.find("offset")->fail("offset must be a number of seconds >= 0, got " + ascari::Value::format_number(parameters.offset));
    parameters.topic = p.get("topic", parameters.topic);
    parameters.payload = p.get("payload", parameters.payload);
    parameters.v = p.get("v", parameters.v);
    parameters.w = p.get("w", parameters.w);

    x_ = find(agent.state_names(), "x");
    y_ = find(agent.state_names(), "y");
    theta_ = find(agent.state_names(), "theta");
    const std::vector<std::string>& commands = agent.command_names();
    v_ = find(commands, "v");
    w_ = find(commands, "w");
    for (const auto& [key, value, id] : {std::tuple{"v", parameters.v, v_}, std::tuple{"w", parameters.w, w_}})
      if (value != 0 && id == absent) {
        std::string known;
        for (const std::string& c : commands) known += (known.empty() ? "" : ", ") + c;
        p.find(key)->fail(std::string(key) + " is not 0, but the behaviour '" + agent.behavior() + "' has no control command '" + key +
                          "' (it has: " + (known.empty() ? "none" : known) + ")");
      }
    sent_out_ = find(commands, "beacon_sent");
    heard_out_ = find(commands, "beacon_heard");
    heard_from_out_ = find(commands, "beacon_heard_from");
    gaps_out_ = find(commands, "beacon_gaps");

    // Watched rather than set at each broadcast: reporting then costs nothing at the step.
    agent.metrics().watch("beacons_sent", sent_);
    agent.metrics().watch("beacons_heard", heard_);
    agent.metrics().watch("beacon_gaps", gaps_);
    v_value_ = parameters.v;
    w_value_ = parameters.w;
    broadcast_ = ascari::Periodic(parameters.period, parameters.offset);
    receiver_.emplace(agent, parameters.topic);
    sender_.emplace(agent, parameters.topic);
    more_senders_.reserve(8);  // now, next to the rest of this agent in memory
    message_.padding.assign(parameters.payload, 0xa5);
    reset();
  }

  void control(ascari::ControlStep& step) override {
    receiver_->receive([this](const ascari::Message<BeaconMessage>& m) {
      ++heard_;
      std::uint64_t& expected = expected_counter(m.sender_id);
      if (m.data.counter != expected) ++gaps_;
      expected = m.data.counter + 1;
    });
    if (v_ != absent) step.command(ascari::CommandId{v_}, v_value_);
    if (w_ != absent) step.command(ascari::CommandId{w_}, w_value_);

    if (broadcast_.due(step.time())) {
      message_.x = x_ != absent ? step.states()[x_] : nan();
      message_.y = y_ != absent ? step.states()[y_] : nan();
      message_.theta = theta_ != absent ? step.states()[theta_] : nan();
      message_.counter = sent_;
      sender_->send(message_);
      ++sent_;
    }
    if (sent_out_ != absent) step.command(ascari::CommandId{sent_out_}, static_cast<double>(sent_));
    if (heard_out_ != absent) step.command(ascari::CommandId{heard_out_}, static_cast<double>(heard_));
    if (heard_from_out_ != absent) step.command(ascari::CommandId{heard_from_out_}, static_cast<double>(senders_heard_));
    if (gaps_out_ != absent) step.command(ascari::CommandId{gaps_out_}, static_cast<double>(gaps_));
    // Until the next broadcast only a message changes anything here.
    step.idle_until(broadcast_.next());
  }

  void reset() override {
    broadcast_.reset();
    sent_ = heard_ = gaps_ = 0;
    near_count_ = 0;
    misses_ = 0;
    crowded_for_ = 0;
    newcomers_ = 0;
    senders_heard_ = 0;
    more_senders_.clear();
  }

  // Nothing to report and nothing to free by hand: the counters are in the commands.
  void destroy() override {}

private:
  // An index among states or commands; `absent` when there is none of that name. Not an
  // optional: half the size, so that what control() reads at every step fits in two lines.
  static constexpr std::uint32_t absent = std::numeric_limits<std::uint32_t>::max();
  static std::uint32_t find(const std::vector<std::string>& names, const char* name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? absent : static_cast<std::uint32_t>(it - names.begin());
  }
  static double nan() { return std::numeric_limits<double>::quiet_NaN(); }

  // The counter expected next from a sender, 0 for one not heard before. The senders heard
  // last are kept in the object itself, among the lines the engine asks for ahead, the latest
  // first: an agent hears from a handful of neighbours at a time, and a table in the heap was a
  // cache miss that the first look-up of a step waited for (a tenth of a 10,000-agent step).
  // A sender that leaves them writes its counter into a vector sorted by id, where it stays
  // (stale while the sender is among the near ones again): only a new neighbour, or one come
  // back, reads the vector, and no step moves its entries but to add a sender.
  // Once the near ones are full, a sender met anew takes the last place, where the next one
  // met anew replaces it unless it is heard again first, and only one in eight the first
  // place: with seven or eight senders heard in turn, each taking the first place would push
  // out the one heard next, and every look-up would miss; the one in eight lets a whole new
  // neighbourhood in. In a crowd, where far more senders are heard in turn than the near ones
  // hold, when half the look-ups or more miss, the vector alone is used for the next ones, then
  // the near ones are tried again (the neighbours may have changed) for a few misses.
  std::uint64_t& expected_counter(std::uint32_t sender) {
    if (crowded_for_ > 0) {
      if (--crowded_for_ == 0) misses_ = crowded_misses - 4 * miss_weight;
      return in_more_or_added(sender);
    }
    std::uint32_t i = 0;
    while (i < near_count_ && near_ids_[i] != sender) ++i;
    std::uint64_t counter = 0;
    std::uint32_t place = 0;  // where the sender ends up: first, or a newcomer last
    if (i < near_count_) {
      misses_ -= misses_ > 0;
      counter = near_counters_[i];
    } else if (misses_ >= crowded_misses) {
      for (std::uint32_t k = 0; k < near_count_; ++k) keep_in_more(near_ids_[k], near_counters_[k]);
      near_count_ = 0;
      crowded_for_ = crowded_look_ups;
      return in_more_or_added(sender);
    } else {
      misses_ += miss_weight;
      if (const SenderCounter* known = find_in_more(sender)) {
        counter = known->second;
      } else {
        ++senders_heard_;
      }
      if (near_count_ < near_capacity) {
        ++near_count_;
      } else {
        --i;  // the sender heard least lately leaves the near ones
        keep_in_more(near_ids_[i], near_counters_[i]);
        if (++newcomers_ % 8 != 0) place = i;
      }
    }
    near_ids_[i] = sender;
    near_counters_[i] = counter;
    // Brought to its place in swaps, which stay instructions: as a copy, the compiler makes it
    // a call to memmove, costlier than moving these few bytes.
    for (; i > place; --i) {
      std::swap(near_ids_[i], near_ids_[i - 1]);
      std::swap(near_counters_[i], near_counters_[i - 1]);
    }
    return near_counters_[place];
  }
  using SenderCounter = std::pair<std::uint32_t, std::uint64_t>;  // (sender id, counter expected next)
  std::vector<SenderCounter>::iterator position_in_more(std::uint32_t sender) {
    return std::lower_bound(more_senders_.begin(), more_senders_.end(), sender,
                            [](const SenderCounter& e, std::uint32_t id) { return e.first < id; });
  }
  SenderCounter* find_in_more(std::uint32_t sender) {
    const auto it = position_in_more(sender);
    return it != more_senders_.end() && it->first == sender ? &*it : nullptr;
  }
  // The sender's counter in the vector, with an entry (counter 0) made if it had none.
  std::uint64_t& entry_in_more(std::uint32_t sender, bool& added) {
    const auto it = position_in_more(sender);
    added = it == more_senders_.end() || it->first != sender;
    return added ? more_senders_.insert(it, {sender, 0})->second : it->second;
  }
  // A look-up in a crowd, by the vector alone: a sender not in it is a new one.
  std::uint64_t& in_more_or_added(std::uint32_t sender) {
    bool added = false;
    std::uint64_t& counter = entry_in_more(sender, added);
    senders_heard_ += added;
    return counter;
  }
  void keep_in_more(std::uint32_t sender, std::uint64_t counter) {
    bool added = false;
    entry_in_more(sender, added) = counter;
  }

  // What control() reads at every step, in its first 192 bytes, the lines the engine asks for
  // ahead (docs/writing-a-control-law.md): up to the first 16 bytes of the receiving end of the
  // topic, whose topic name, which receive() reads only to report an error, comes after them.
  // The sending end (read at one step in ten) is after that.
  static constexpr std::uint32_t near_capacity = 6;
  // A miss counts one, a hit takes one off: at crowded_misses (48 misses in a row, or more
  // than half the look-ups missing for a while) the agent is in a crowd.
  static constexpr std::uint8_t miss_weight = 1, crowded_misses = 48, crowded_look_ups = 255;
  ascari::Periodic broadcast_;
  std::uint32_t v_ = absent, w_ = absent;
  std::uint32_t sent_out_ = absent, heard_out_ = absent, heard_from_out_ = absent, gaps_out_ = absent;
  std::uint32_t near_count_ = 0;
  std::uint32_t near_ids_[near_capacity] = {};  // the senders heard last, the latest first (but a newcomer last)
  std::uint8_t misses_ = 0;  // of the near ones, lately
  std::uint8_t crowded_for_ = 0;  // look-ups left in a crowd, with the vector alone
  std::uint8_t newcomers_ = 0;  // senders met anew while the near ones were full, modulo 256
  std::uint64_t near_counters_[near_capacity] = {};  // the counter expected next from each
  std::uint64_t sent_ = 0, heard_ = 0, gaps_ = 0;
  double v_value_ = 0, w_value_ = 0;  // the constant commands
  std::optional<ascari::Receiver<BeaconMessage>> receiver_;
  std::vector<SenderCounter> more_senders_;  // the senders that left the near ones, by id
  std::uint64_t senders_heard_ = 0;
  // Read only when messages go, in two lines: the sender's topic name, which send() does not
  // read, last.
  BeaconMessage message_;
  std::uint32_t x_ = absent, y_ = absent, theta_ = absent;
  std::optional<ascari::Sender<BeaconMessage>> sender_;
};

}  // namespace

ASCARI_PLUGIN(Beacon)

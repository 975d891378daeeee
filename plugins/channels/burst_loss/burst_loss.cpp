// burst_loss: the Gilbert-Elliott model, losses in bursts as real radios have them. Each link
// (sender, receiver) is a two-state chain, good or bad, that moves once per message on the
// link: from good to bad with probability p_good_bad, from bad to good with p_bad_good; the
// message is then lost with probability loss_good or loss_bad of the state it finds. Links
// start good. In the long run a link is bad a fraction p_good_bad / (p_good_bad + p_bad_good)
// of the time, and a bad spell lasts 1 / p_bad_good messages on average.
//
// Parameters:
//   p_good_bad  0.01  chance per message that a good link turns bad, in [0, 1]
//   p_bad_good  0.1   chance per message that a bad link turns good, in [0, 1]
//   loss_good   0     chance that a message is lost on a good link, in [0, 1]
//   loss_bad    1     chance that a message is lost on a bad link, in [0, 1]
//   Drops have the reason "burst loss (bad state)" or "burst loss (good state)".
//
// Example (bursts of 5 messages on average, a link bad 1/6 of the time):
//   COMMUNICATION:
//   - plugin: range
//   - plugin: burst_loss
//     p_good_bad: 0.04
//     p_bad_good: 0.2
//
// Reproducibility: two draws per message and link (the move, then the loss) from
// ascari::LinkRandom with this stage's seed, so a link's realisation depends only on the SEED
// and on the messages its sender sent, whatever the other agents send.
#include <ascari/filter_module.hpp>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace {

struct BurstParameters {
  double p_good_bad = 0.01;
  double p_bad_good = 0.1;
  double loss_good = 0.0;
  double loss_bad = 1.0;
};

class BurstLoss : public ascari::FilterModule {
public:
  static ascari::PluginDescription describe() {
    const BurstParameters d;
    using ascari::Value;
    return {"burst_loss",
            "1.0",
            "Gilbert-Elliott losses: each link is good or bad, changes state per message, and loses messages with the "
            "probability of its state (bursts of losses, as real radios have).",
            {{"p_good_bad", Value::format_number(d.p_good_bad), "chance per message that a good link turns bad, in [0, 1]"},
             {"p_bad_good", Value::format_number(d.p_bad_good), "chance per message that a bad link turns good, in [0, 1]"},
             {"loss_good", Value::format_number(d.loss_good), "chance that a message is lost on a good link, in [0, 1]"},
             {"loss_bad", Value::format_number(d.loss_bad), "chance that a message is lost on a bad link, in [0, 1]"}}};
  }

  void init(const ascari::ChannelSetup& setup) override {
    change(setup.parameters);
    random_ = ascari::LinkRandom(setup.seed);
    rows_.resize(setup.agents);
  }
  // Links keep their state (good or bad) across a change.
  void change(const ascari::Parameters& changed) override {
    parameters_.p_good_bad = changed.number_in("p_good_bad", parameters_.p_good_bad, 0.0, 1.0);
    parameters_.p_bad_good = changed.number_in("p_bad_good", parameters_.p_bad_good, 0.0, 1.0);
    parameters_.loss_good = changed.number_in("loss_good", parameters_.loss_good, 0.0, 1.0);
    parameters_.loss_bad = changed.number_in("loss_bad", parameters_.loss_bad, 0.0, 1.0);
  }

  // A sender's calls touch only its own row, made in init() for every agent of the world.
  bool concurrent_senders() const override { return true; }
  void forward(const ascari::MessageInfo& message, ascari::AgentId receiver, ascari::Verdict& verdict) override {
    bool& bad = link(message.sender, receiver).bad;
    const auto [move, loss] = random_.uniforms<2>(message, receiver);
    bad = bad ? !(move < parameters_.p_bad_good) : move < parameters_.p_good_bad;
    if (loss < (bad ? parameters_.loss_bad : parameters_.loss_good))
      verdict.drop(bad ? "burst loss (bad state)" : "burst loss (good state)");
  }

private:
  struct Link {
    ascari::AgentId receiver;
    bool bad = false;
  };

  // The link's entry in its sender's row, made good on the link's first message. A row made
  // here (a sender beyond the world's agents) is made on one thread only, as a stage driven
  // without the server's threads is.
  Link& link(ascari::AgentId sender, ascari::AgentId receiver) {
    if (sender >= rows_.size()) rows_.resize(static_cast<std::size_t>(sender) + 1);
    std::vector<Link>& row = rows_[sender];
    auto at = std::lower_bound(row.begin(), row.end(), receiver, [](const Link& l, ascari::AgentId r) { return l.receiver < r; });
    if (at == row.end() || at->receiver != receiver) at = row.insert(at, Link{receiver});
    return *at;
  }

  BurstParameters parameters_;
  ascari::LinkRandom random_;
  // Per sender, its links' states sorted by receiver: a broadcast's receivers come in
  // ascending order, so its look-ups stay in one short row.
  std::vector<std::vector<Link>> rows_;
};

}  // namespace

ASCARI_PLUGIN(BurstLoss)

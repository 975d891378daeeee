// drop: random loss. Each (message, receiver) pair is lost independently with probability
// `probability`; a broadcast heard by five agents makes five independent draws.
//
// Parameters:
//   probability  0.1   chance, in [0, 1], that a pair is lost (reason "random loss")
//
// Example:
//   COMMUNICATION:
//   - plugin: range
//   - plugin: drop
//     probability: 0.25
//
// Reproducibility: the draws come from ascari::LinkRandom seeded with this stage's own seed
// (derived from the world's SEED and the stage's place in the chain), one per message and
// link (sender, receiver). A sender's n-th message is lost on a link or not whatever the other
// agents send, the thread count or the process layout. Change SEED for another realisation.
#include <ascari/filter_module.hpp>

#include <string>

namespace {

struct DropParameters {
  double probability = 0.1;
};

class Drop : public ascari::FilterModule {
public:
  static ascari::PluginDescription describe() {
    const DropParameters d;
    return {"drop",
            "1.0",
            "Loses each (message, receiver) pair independently with a fixed probability, from a seeded "
            "stream per link (reproducible for a SEED, independent of other links' traffic).",
            {{"probability", ascari::Value::format_number(d.probability),
              "chance in [0, 1] that a message is lost on its way to one receiver (reason \"random loss\")"}}};
  }

  void init(const ascari::ChannelSetup& setup) override {
    change(setup.parameters);
    random_ = ascari::LinkRandom(setup.seed);
  }
  void change(const ascari::Parameters& changed) override {
    parameters_.probability = changed.number_in("probability", parameters_.probability, 0.0, 1.0);
  }

  // LinkRandom keeps nothing between draws, and the parameters are only read.
  bool concurrent_senders() const override { return true; }
  void forward(const ascari::MessageInfo& message, ascari::AgentId receiver, ascari::Verdict& verdict) override {
    if (parameters_.probability <= 0.0) return;
    if (random_.uniform(message, receiver) < parameters_.probability) verdict.drop("random loss");
  }

private:
  DropParameters parameters_;
  ascari::LinkRandom random_;
};

}  // namespace

ASCARI_PLUGIN(Drop)

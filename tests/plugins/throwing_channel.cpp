// A channel stage that fails on purpose: throws from forward() once a message sent at or
// after `at_step` reaches it, so tests can see how a run reports a failing stage; with
// `concurrent: 1`, on several threads at once.
#include <ascari/filter_module.hpp>

#include <stdexcept>

namespace {

class ThrowingChannel : public ascari::FilterModule {
public:
  static ascari::PluginDescription describe() {
    return {"throwing_channel", "1", "throws from forward() from a given step on", {{"at_step", "0", "the first sending step that throws"}, {"concurrent", "0", "1: may forward for several senders at once"}}};
  }
  void init(const ascari::ChannelSetup& setup) override {
    at_step_ = static_cast<std::uint64_t>(setup.parameters.get("at_step", 0.0));
    concurrent_ = setup.parameters.get("concurrent", 0.0) != 0;
  }
  bool concurrent_senders() const override { return concurrent_; }
  void forward(const ascari::MessageInfo& message, ascari::AgentId, ascari::Verdict&) override {
    if (message.sent_step >= at_step_) throw std::runtime_error("the channel model broke");
  }

private:
  std::uint64_t at_step_ = 0;
  bool concurrent_ = false;
};

}  // namespace

ASCARI_PLUGIN(ThrowingChannel)

// Sets a NaN command from step `nan_at_step` on.
#include <ascari/control_law.hpp>

#include <limits>

class NanLaw : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() { return {"nan_law", "1", "returns NaN on purpose", {{"nan_at_step", "5", ""}}}; }
  void init(ascari::AgentSetup& agent) override {
    at_ = agent.parameters().get<std::uint64_t>("nan_at_step", 5);
    w_ = agent.command("w");
  }
  void control(ascari::ControlStep& step) override {
    step.command(w_, step.step() >= at_ ? std::numeric_limits<double>::quiet_NaN() : 0.1);
  }

private:
  std::uint64_t at_ = 0;
  ascari::CommandId w_{};
};

ASCARI_PLUGIN(NanLaw)

// Throws from control() at the step given by parameter `fail_at_step` (or from init when
// `fail_in_init` is true).
#include <ascari/control_law.hpp>

#include <stdexcept>

class ThrowingLaw : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() { return {"throwing_law", "1", "fails on purpose", {{"fail_at_step", "10", ""}}}; }
  void init(ascari::AgentSetup& agent) override {
    if (agent.parameters().get("fail_in_init", false)) throw std::runtime_error("refusing to start");
    fail_at_ = agent.parameters().get<std::uint64_t>("fail_at_step", 10);
  }
  void control(ascari::ControlStep& step) override {
    if (step.step() == fail_at_) throw std::runtime_error("sensor exploded");
    step.command("v", 1.0);
  }

private:
  std::uint64_t fail_at_ = 0;
};

ASCARI_PLUGIN(ThrowingLaw)

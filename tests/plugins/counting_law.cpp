// Drives with constant commands `v` and `w` and counts its calls into the command `calls`
// when the behaviour has one, so that tests can see when control() ran.
#include <ascari/control_law.hpp>

#include <algorithm>

class CountingLaw : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() {
    return {"counting_law", "1", "constant commands; counts calls", {{"v", "0", "speed"}, {"w", "0", "turn rate"}}};
  }
  void init(ascari::AgentSetup& agent) override {
    v_ = agent.parameters().get("v", 0.0);
    w_ = agent.parameters().get("w", 0.0);
    const auto& names = agent.command_names();
    has_calls_ = std::find(names.begin(), names.end(), "calls") != names.end();
  }
  void control(ascari::ControlStep& step) override {
    step.command("v", v_);
    step.command("w", w_);
    if (has_calls_) step.command("calls", ++calls_);
  }
  void reset() override { calls_ = 0; }

private:
  double v_ = 0, w_ = 0, calls_ = 0;
  bool has_calls_ = false;
};

ASCARI_PLUGIN(CountingLaw)

// consensus: distributed average consensus on a number. Every `period` seconds each agent
// moves its value toward the values its neighbours last told it,
//
//   x <- x + epsilon * sum over neighbours j heard since the last update of (x_j - x),
//
// then broadcasts the new value on `topic`. With links that are symmetric (range with equal
// radii, no loss) the sum of the values is kept and every value converges to the average of
// the initial ones, provided epsilon < 1 / (the largest number of neighbours); with losses or
// one-way links the values still agree in the end, on a value near the average.
//
// Parameters:
//   value    0            the initial value (an expression: 'i' with COUNT gives 0, 1, 2, ...)
//   epsilon  0.1          step size, > 0
//   period   0.1          seconds between two updates (and broadcasts), > 0
//   topic    "consensus"  topic of the broadcasts
//
// When the behaviour has a control command named consensus_value, the current value is
// written there at every control step (records and tests read it). Other commands stay 0.
// Metrics: `value` (the agent's latest: over the agents, max - min is the consensus error at
// the end of the run, and `mean` the value agreed on) and the series `value` (one sample per
// update) for the error over time.
#include <ascari/neighbours.hpp>
#include <ascari/periodic.hpp>
#include <ascari/transceiver.hpp>

#include <algorithm>
#include <memory>
#include <optional>
#include <string>

namespace {

class Consensus : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() {
    return {"consensus",
            "1.0",
            "Average consensus on a number: every period, x += epsilon * sum of (neighbour's x - x) over the "
            "neighbours heard, then broadcast x (written to the command consensus_value when there is one).",
            {{"value", "0", "initial value"},
             {"epsilon", "0.1", "step size (> 0; below 1 / the largest number of neighbours for convergence)"},
             {"period", "0.1", "seconds between updates (> 0)"},
             {"topic", "consensus", "topic of the broadcasts"}}};
  }

  void init(ascari::AgentSetup& agent) override {
    agent_ = &agent;
    const ascari::Parameters& p = agent.parameters();
    initial_ = p.get("value", 0.0);
    epsilon_ = p.number_in("epsilon", 0.1, 1e-12, 1e12);
    update_ = ascari::Periodic(p.number_in("period", 0.1, 1e-9, 1e12));
    const std::vector<std::string>& commands = agent.command_names();
    const auto it = std::find(commands.begin(), commands.end(), "consensus_value");
    if (it != commands.end()) value_out_ = ascari::CommandId{static_cast<std::size_t>(it - commands.begin())};
    channel_ = std::make_unique<ascari::Transceiver<double>>(agent, p.get<std::string>("topic", "consensus"));
    heard_.reserve(8);
    reset();
  }

  void control(ascari::ControlStep& step) override {
    heard_.receive_from(*channel_);  // the latest value of each neighbour counts once per update
    if (update_.due(step.time())) {
      double pull = 0;
      for (const auto& n : heard_) pull += n.data - x_;
      x_ += epsilon_ * pull;
      heard_.clear();
      channel_->send(x_);
      agent_->metrics().set("value", x_);
      agent_->metrics().sample("value", step.time(), x_);
    }
    if (value_out_) step.command(*value_out_, x_);
  }

  void reset() override {
    x_ = initial_;
    update_.reset();
    heard_.clear();
  }
  void destroy() override {}

private:
  ascari::AgentSetup* agent_ = nullptr;
  double initial_ = 0, epsilon_ = 0.1;
  ascari::Periodic update_;
  double x_ = 0;
  std::optional<ascari::CommandId> value_out_;
  std::unique_ptr<ascari::Transceiver<double>> channel_;
  ascari::Neighbours<double> heard_;  // since the last update
};

}  // namespace

ASCARI_PLUGIN(Consensus)

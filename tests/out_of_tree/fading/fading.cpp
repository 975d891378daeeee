// A channel stage whose loss grows with distance: a message from s to r is lost with
// probability (d / range)^exponent, d being their distance, and always beyond `range`.
#include <ascari/filter_module.hpp>

#include <cmath>
#include <vector>

class Fading : public ascari::FilterModule {
public:
  static ascari::PluginDescription describe() {
    return {"fading",
            "1.0",
            "Loss grows with distance: p = (d / range)^exponent, everything beyond range is lost.",
            {{"range", "50", "distance (m) at which every message is lost"},
             {"exponent", "2", "how fast the loss grows with distance"}}};
  }

  void init(const ascari::ChannelSetup& setup) override {
    range_ = setup.parameters.get("range", 50.0);
    exponent_ = setup.parameters.get("exponent", 2.0);
    if (!(range_ > 0)) setup.parameters.find("range")->fail("range must be positive");
    random_ = ascari::LinkRandom(setup.seed);
  }

  // Only states are seen here: remember the positions for forward().
  void updateFilter(const ascari::AgentStates& states, ascari::FilterTable&) override {
    positions_.resize(states.agents.size());
    for (std::size_t i = 0; i < states.agents.size(); ++i) positions_[i] = {states.agents[i].x, states.agents[i].y};
  }

  // forward() only reads the positions, and LinkRandom keeps nothing: senders may run at once.
  bool concurrent_senders() const override { return true; }

  void forward(const ascari::MessageInfo& message, ascari::AgentId receiver, ascari::Verdict& verdict) override {
    const auto [xs, ys] = positions_[message.sender];
    const auto [xr, yr] = positions_[receiver];
    const double loss = std::pow(std::min(1.0, std::hypot(xs - xr, ys - yr) / range_), exponent_);
    if (random_.uniform(message, receiver) < loss) verdict.drop("faded");
  }

private:
  double range_ = 0, exponent_ = 0;
  ascari::LinkRandom random_;
  std::vector<std::pair<double, double>> positions_;
};

ASCARI_PLUGIN(Fading)

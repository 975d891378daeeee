// What a plugin shows of itself while it runs: drawings for the viewers (ascari/drawing.hpp)
// and metrics for the run's statistics (ascari/metrics.hpp). Control laws reach it through
// their AgentSetup, world plugins through their WorldSetup.
#pragma once

#include <ascari/drawing.hpp>
#include <ascari/metrics.hpp>

namespace ascari {

class Publisher {
public:
  // Shapes in world coordinates that viewers draw over the world.
  Drawings& drawings() { return drawings_; }
  const Drawings& drawings() const { return drawings_; }
  // Figures about the run for --stats and ascari-sweep.
  Metrics& metrics() { return metrics_; }
  const Metrics& metrics() const { return metrics_; }

private:
  Drawings drawings_;
  Metrics metrics_;
};

}  // namespace ascari

// Drives an Engine for a run: how long, how fast (real-time factor), what is recorded, the
// progress line and the summary. Stops cleanly on request (SIGINT) or on a failing control
// law, with the record complete up to the last finished step.
#pragma once

#include "engine.hpp"
#include "observer_control.hpp"
#include "real_agents.hpp"

#include <atomic>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>

namespace ascari {

// Told how the run goes, on the run's thread; must return at once (never wait for a peer).
class RunListener {
public:
  virtual ~RunListener() = default;
  virtual void stepped(Engine& engine) = 0;  // after each step
  virtual void waiting(Engine& engine) = 0;  // every few milliseconds while paused, and before stepping on
};

struct RunOptions {
  std::optional<double> duration;  // overrides DURATION; neither: until stopped
  double real_time_factor = 0;     // 0: as fast as possible; `control`'s speed replaces it
  std::filesystem::path record;    // empty: none
  std::filesystem::path trace;     // per-message events (TraceWriter); empty: none
  bool progress = false;           // a progress line updated in place on `progress_stream`
  RunControl* control = nullptr;   // pause, single steps, speed and stop, applied between steps
  RunListener* listener = nullptr;
};

// What the control laws reported (ascari/metrics.hpp), per agent that reported anything.
struct AgentMetrics {
  std::string agent;
  std::vector<std::pair<std::string, double>> values;
  std::vector<Metrics::Series> series;
};

struct RunSummary {
  std::size_t agents = 0;
  std::uint64_t steps = 0;
  double sim_time = 0;
  double wall_time = 0;  // while stepping: time paused is not counted
  double rtf = 0;
  unsigned threads = 1;
  bool interrupted = false;
  std::string failure;  // empty when the run ended normally
  double time_step = 0;
  MessageStats messages;
  std::vector<std::string> agent_names;
  std::optional<RealAgentsStats> real_agents;  // when the world has real agents and their port was open
  GroundTruthStats ground_truth;
  std::vector<AgentMetrics> metrics;        // the control laws'
  std::vector<AgentMetrics> world_metrics;  // the world plugins', `agent` their plugin name
};

RunSummary run_simulation(Engine& engine, const RunOptions& options, const std::atomic<bool>& stop_requested,
                          std::ostream& progress_stream);

std::string summary_text(const RunSummary& summary);
void write_stats_json(const std::filesystem::path& file, const RunSummary& summary);  // throws std::runtime_error

}  // namespace ascari

#include "simulation_run.hpp"

#include "record_writer.hpp"
#include "trace_writer.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <thread>

namespace ascari {

namespace {
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }
}  // namespace

RunSummary run_simulation(Engine& engine, const RunOptions& options, const std::atomic<bool>& stop_requested,
                          std::ostream& progress_stream) {
  const WorldConfig& world = engine.world();
  const StateDatabase& db = engine.database();
  const std::optional<double> duration = options.duration ? options.duration : world.duration;
  const std::uint64_t last_step = duration ? world.steps_for(*duration) : std::numeric_limits<std::uint64_t>::max();

  std::unique_ptr<RecordWriter> record;
  if (!options.record.empty()) {
    record = std::make_unique<RecordWriter>(options.record, world);
    record->write(db);
  }
  std::unique_ptr<TraceWriter> trace;
  if (!options.trace.empty()) {
    trace = std::make_unique<TraceWriter>(options.trace, db, engine.message_stats(), world.time_step);
    engine.keep_message_events(true);
  }

  RunSummary summary;
  summary.agents = db.size();
  summary.threads = engine.threads();
  const Clock::time_point start = Clock::now();
  Clock::time_point next_progress = start;
  const std::uint64_t first_step = db.step();
  // Pacing counts from the last change of speed or the end of the last pause.
  double speed = options.control ? options.control->speed() : options.real_time_factor;
  Clock::time_point pace_wall = start;
  double pace_sim = db.time();
  double paused_for = 0;
  try {
    while (db.step() < last_step) {
      if (stop_requested.load(std::memory_order_relaxed) || (options.control && options.control->stop_requested())) {
        summary.interrupted = true;
        break;
      }
      if (options.control && options.control->holding()) {
        const Clock::time_point asked = Clock::now();
        const bool go = options.control->next_step(std::chrono::milliseconds(20));
        paused_for += seconds_since(asked);
        pace_wall = Clock::now();
        pace_sim = db.time();
        // Also right before stepping on, so that it starts from what it saw while paused.
        if (options.listener) options.listener->waiting(engine);
        if (!go) continue;
      }
      if (options.control && options.control->speed() != speed) {
        speed = options.control->speed();
        pace_wall = Clock::now();
        pace_sim = db.time();
      }
      if (options.control) options.control->set_stepping(true);
      engine.step();
      if (options.control) options.control->set_stepping(false);
      if (record && db.step() % world.record_every == 0) record->write(db);
      if (trace) trace->write(engine.message_events());
      if (options.listener) options.listener->stepped(engine);
      if (options.control) options.control->step_taken();
      if (speed > 0) {
        const auto due = pace_wall + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>((db.time() - pace_sim) / speed));
        if (Clock::now() < due) std::this_thread::sleep_until(due);
      }
      if (options.progress && (db.step() & 63) == 0 && Clock::now() >= next_progress) {
        const double wall = seconds_since(start) - paused_for;
        progress_stream << fmt::format("\rt = {:.3f} s  step {}  {:.0f} steps/s  {:.1f}x real time   ", db.time(), db.step(),
                                       static_cast<double>(db.step() - first_step) / wall, db.time() / wall)
                        << std::flush;
        next_progress = Clock::now() + std::chrono::milliseconds(250);
      }
    }
    engine.finish();
  } catch (const std::exception& e) {
    summary.failure = e.what();
  }
  if (options.progress) progress_stream << "\n" << std::flush;
  if (record) record->flush();
  if (trace) {
    trace->flush();
    engine.keep_message_events(false);
  }
  summary.steps = db.step() - first_step;
  summary.sim_time = db.time();
  summary.wall_time = seconds_since(start) - paused_for;
  summary.rtf = summary.wall_time > 0 ? summary.sim_time / summary.wall_time : 0;
  summary.time_step = world.time_step;
  summary.messages = engine.message_stats();
  for (std::size_t i = 0; i < db.size(); ++i) summary.agent_names.push_back(db.agent(i).name);
  if (engine.real_agents()) summary.real_agents = engine.real_agents()->stats();
  summary.ground_truth = engine.ground_truth();
  for (std::size_t i = 0; i < db.size(); ++i)
    if (const Metrics* m = engine.metrics(i); m && !m->empty()) summary.metrics.push_back({db.agent(i).name, m->values(), m->series()});
  for (const auto& w : engine.world_plugins())
    if (!w->metrics().empty()) summary.world_metrics.push_back({w->label(), w->metrics().values(), w->metrics().series()});
  return summary;
}

namespace {
// The delivery delay at quantile q (0..1), in seconds, from the histogram in steps.
double delay_quantile(const RunSummary& s, double q) {
  const std::uint64_t total = s.messages.delivered;
  if (total == 0) return 0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
  std::uint64_t seen = 0;
  for (const auto& [steps, count] : s.messages.delay_steps) {
    seen += count;
    if (seen >= std::max<std::uint64_t>(rank, 1)) return static_cast<double>(steps) * s.time_step;
  }
  return static_cast<double>(s.messages.delay_steps.rbegin()->first) * s.time_step;
}

// A line per real agent, and one for the datagrams the real-agent port refused.
std::string real_agents_text(const RunSummary& s) {
  if (!s.real_agents) return {};
  std::string text;
  for (const RealAgentStats& a : s.real_agents->agents)
    text += fmt::format("\nreal agent {}: {}; {} state reports taken, {} ignored (out of order); lost {} time{}; messages {} in, {} out, {} "
                        "undeliverable",
                        a.name, status_name(a.status), a.reports_taken, a.reports_ignored, a.times_lost, a.times_lost == 1 ? "" : "s",
                        a.messages_in, a.messages_out, a.undeliverable);
  if (s.real_agents->refused > 0) {
    std::string kinds;
    for (const auto& [kind, count] : s.real_agents->refused_by_kind) kinds += fmt::format("{}{} {}", kinds.empty() ? "" : ", ", count, kind);
    text += fmt::format("\nreal-agent port UDP {}: {} datagrams refused ({})", s.real_agents->port, s.real_agents->refused, kinds);
  }
  return text;
}

// The ground truth, and each metric the laws reported, summed up over the agents.
struct MetricSummary {
  std::string name;
  double sum = 0, min = 0, max = 0;
  std::size_t agents = 0;
  double mean() const { return sum / static_cast<double>(agents); }
};

std::vector<MetricSummary> summarise(const std::vector<AgentMetrics>& metrics) {
  std::vector<MetricSummary> out;
  for (const AgentMetrics& a : metrics)
    for (const auto& [name, value] : a.values) {
      auto it = std::find_if(out.begin(), out.end(), [&](const MetricSummary& m) { return m.name == name; });
      if (it == out.end()) it = out.insert(out.end(), {name, 0, value, value, 0});
      it->sum += value;
      it->min = std::min(it->min, value);
      it->max = std::max(it->max, value);
      ++it->agents;
    }
  return out;
}

std::string metrics_text(const RunSummary& s) {
  const GroundTruthStats& g = s.ground_truth;
  std::string text;
  if (std::isfinite(g.min_distance))
    text += fmt::format("\nground truth: closest approach {:.3f} m ({} and {}, t = {:.3f} s)", g.min_distance, g.min_distance_pair[0],
                        g.min_distance_pair[1], g.min_distance_time);
  if (g.collision_distance)
    text += fmt::format("; {} collision{} (closer than {} m)", g.collisions, g.collisions == 1 ? "" : "s", *g.collision_distance);
  for (const AgentMetrics& w : s.world_metrics)
    for (const auto& [name, value] : w.values) text += fmt::format("\nmetric {}.{}: {:.6g}", w.agent, name, value);
  for (const MetricSummary& m : summarise(s.metrics))
    text += fmt::format("\nmetric {}: mean {:.6g}, min {:.6g}, max {:.6g}, sum {:.6g} over {} agent{}", m.name, m.mean(), m.min, m.max,
                        m.sum, m.agents, m.agents == 1 ? "" : "s");
  return text;
}
}  // namespace

std::string summary_text(const RunSummary& s) {
  std::string text = fmt::format("{} agents, {} steps, {:.3f} s simulated in {:.3f} s wall ({:.1f}x real time, {} thread{}){}",
                                 s.agents, s.steps, s.sim_time, s.wall_time, s.rtf, s.threads, s.threads == 1 ? "" : "s",
                                 s.interrupted ? ", interrupted" : "");
  const MessageStats& m = s.messages;
  if (m.sent == 0) return text + real_agents_text(s) + metrics_text(s);
  text += fmt::format("\nmessages: {} sent, {} deliveries, {} dropped, {} in flight; delay median {:.3f} s, 99% {:.3f} s", m.sent,
                      m.delivered, m.dropped, m.in_flight, delay_quantile(s, 0.5), delay_quantile(s, 0.99));
  for (const StageStats& stage : m.stages)
    if (stage.dropped > 0) {
      std::string reasons;
      for (const auto& [reason, count] : stage.reasons) reasons += fmt::format("{}{} {}", reasons.empty() ? "" : ", ", count, reason);
      text += fmt::format("\n  {}{} dropped {} ({})", stage.topic.empty() ? "" : stage.topic + ": ", stage.label(), stage.dropped, reasons);
    }
  return text + real_agents_text(s) + metrics_text(s);
}

void write_stats_json(const std::filesystem::path& file, const RunSummary& s) {
  nlohmann::ordered_json j;
  j["agents"] = s.agents;
  j["steps"] = s.steps;
  j["sim_time"] = s.sim_time;
  j["wall_time"] = s.wall_time;
  j["rtf"] = s.rtf;
  j["threads"] = s.threads;
  j["interrupted"] = s.interrupted;
  j["failure"] = s.failure.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(s.failure);
  const MessageStats& m = s.messages;
  j["messages_sent"] = m.sent;
  j["messages_delivered"] = m.delivered;
  j["messages_dropped"] = m.dropped;
  j["messages_in_flight"] = m.in_flight;
  j["delivery_ratio"] = m.delivered + m.dropped ? nlohmann::ordered_json(static_cast<double>(m.delivered) / static_cast<double>(m.delivered + m.dropped))
                                                : nlohmann::ordered_json();
  j["bytes_sent"] = m.bytes_sent;
  j["bytes_delivered"] = m.bytes_delivered;
  nlohmann::ordered_json delay;
  double sum = 0;
  for (const auto& [steps, count] : m.delay_steps) sum += static_cast<double>(steps * count) * s.time_step;
  delay["mean"] = m.delivered ? sum / static_cast<double>(m.delivered) : 0.0;
  delay["min"] = m.delay_steps.empty() ? 0.0 : static_cast<double>(m.delay_steps.begin()->first) * s.time_step;
  delay["p50"] = delay_quantile(s, 0.5);
  delay["p90"] = delay_quantile(s, 0.9);
  delay["p99"] = delay_quantile(s, 0.99);
  delay["max"] = m.delay_steps.empty() ? 0.0 : static_cast<double>(m.delay_steps.rbegin()->first) * s.time_step;
  j["message_delay"] = delay;
  nlohmann::ordered_json stages = nlohmann::ordered_json::array();
  for (const StageStats& stage : m.stages) {
    nlohmann::ordered_json entry = {{"plugin", stage.plugin}};
    if (!stage.name.empty()) entry["name"] = stage.name;
    if (!stage.topic.empty()) entry["topic"] = stage.topic;
    entry["dropped"] = stage.dropped;
    entry["reasons"] = stage.reasons;
    stages.push_back(std::move(entry));
  }
  j["channel_stages"] = stages;
  nlohmann::ordered_json agents = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < m.agents.size() && m.sent > 0; ++i) {
    const AgentMessageStats& a = m.agents[i];
    agents.push_back({{"agent", s.agent_names[i]},
                      {"sent", a.sent},
                      {"delivered", a.delivered},
                      {"dropped", a.dropped},
                      {"received", a.received},
                      {"bytes_sent", a.bytes_sent},
                      {"bytes_received", a.bytes_received}});
  }
  j["agent_messages"] = agents;
  if (s.real_agents) {
    nlohmann::ordered_json real;
    real["port"] = s.real_agents->port;
    real["datagrams_refused"] = s.real_agents->refused;
    real["refused"] = s.real_agents->refused_by_kind;
    real["agents"] = nlohmann::ordered_json::array();
    for (const RealAgentStats& a : s.real_agents->agents)
      real["agents"].push_back({{"agent", a.name},
                                {"status", status_name(a.status)},
                                {"reports_taken", a.reports_taken},
                                {"reports_ignored", a.reports_ignored},
                                {"times_lost", a.times_lost},
                                {"messages_in", a.messages_in},
                                {"messages_out", a.messages_out},
                                {"undeliverable", a.undeliverable}});
    j["real_agents"] = real;
  }
  nlohmann::ordered_json metrics;
  const GroundTruthStats& g = s.ground_truth;
  if (std::isfinite(g.min_distance)) {
    metrics["min_distance"] = g.min_distance;
    metrics["min_distance_time"] = g.min_distance_time;
    metrics["min_distance_agents"] = {g.min_distance_pair[0], g.min_distance_pair[1]};
  }
  if (g.collision_distance) {
    metrics["collision_distance"] = *g.collision_distance;
    metrics["collisions"] = g.collisions;
    metrics["first_collision_time"] = g.first_collision_time >= 0 ? nlohmann::ordered_json(g.first_collision_time) : nlohmann::ordered_json();
  }
  for (const AgentMetrics& w : s.world_metrics)
    for (const auto& [name, value] : w.values) metrics[w.agent + "." + name] = value;
  for (const MetricSummary& m : summarise(s.metrics))
    metrics[m.name] = {{"mean", m.mean()}, {"min", m.min}, {"max", m.max}, {"sum", m.sum}, {"agents", m.agents}};
  j["metrics"] = metrics;
  const auto each = [](const std::vector<AgentMetrics>& all, const char* who) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const AgentMetrics& a : all) {
      nlohmann::ordered_json entry{{who, a.agent}};
      for (const auto& [name, value] : a.values) entry["values"][name] = value;
      for (const Metrics::Series& series : a.series) {
        nlohmann::ordered_json samples = nlohmann::ordered_json::array();
        for (const auto& [t, v] : series.samples) samples.push_back({t, v});
        entry["series"][series.name] = samples;
      }
      list.push_back(entry);
    }
    return list;
  };
  j["agent_metrics"] = each(s.metrics, "agent");
  if (!s.world_metrics.empty()) j["world_metrics"] = each(s.world_metrics, "plugin");
  if (m.world_sent > 0) j["world_messages"] = {{"sent", m.world_sent}, {"delivered", m.world_delivered}};
  std::ofstream out(file);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write the stats file " + file.string());
}

}  // namespace ascari

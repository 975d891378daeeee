#include "simulation_run.hpp"

#include "record_writer.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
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

  RunSummary summary;
  summary.agents = db.size();
  summary.threads = engine.threads();
  const Clock::time_point start = Clock::now();
  Clock::time_point next_progress = start;
  const std::uint64_t first_step = db.step();
  try {
    while (db.step() < last_step) {
      if (stop_requested.load(std::memory_order_relaxed)) {
        summary.interrupted = true;
        break;
      }
      engine.step();
      if (record && db.step() % world.record_every == 0) record->write(db);
      if (options.real_time_factor > 0) {
        const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>((db.time()) / options.real_time_factor));
        if (Clock::now() < due) std::this_thread::sleep_until(due);
      }
      if (options.progress && (db.step() & 63) == 0 && Clock::now() >= next_progress) {
        const double wall = seconds_since(start);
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
  summary.steps = db.step() - first_step;
  summary.sim_time = db.time();
  summary.wall_time = seconds_since(start);
  summary.rtf = summary.wall_time > 0 ? summary.sim_time / summary.wall_time : 0;
  return summary;
}

std::string summary_text(const RunSummary& s) {
  return fmt::format("{} agents, {} steps, {:.3f} s simulated in {:.3f} s wall ({:.1f}x real time, {} thread{}){}", s.agents,
                     s.steps, s.sim_time, s.wall_time, s.rtf, s.threads, s.threads == 1 ? "" : "s",
                     s.interrupted ? ", interrupted" : "");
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
  std::ofstream out(file);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write the stats file " + file.string());
}

}  // namespace ascari

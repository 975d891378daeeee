// Experiment sweeps (ascari-sweep): the cross product of config values and seeds, each run an
// ascari-server process, headless and in parallel, collected in one tidy CSV (a row per run)
// and plotted with gnuplot. docs/experiments.md.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace ascari {

// One swept key: a path into WORLD ("COMMUNICATION.1.probability", "AGENTS.0.COUNT", "N";
// a leading "WORLD." is allowed) and its values, as they would be written in the config.
struct SweepKey {
  std::string path;
  std::vector<std::string> values;
};

// "KEY=v1,v2,..."; throws std::invalid_argument.
SweepKey parse_sweep_key(const std::string& text);

// A plot of the mean of `metric` (a column of the CSV) against `key`, with 95 % confidence bars.
struct SweepPlot {
  std::string metric;
  std::string key;
  std::string by;  // empty, or a swept key: one line per value of it
};
SweepPlot parse_sweep_plot(const std::string& text);  // "METRIC:KEY[:BY]"; throws std::invalid_argument

struct SweepOptions {
  std::filesystem::path config;
  std::vector<SweepKey> keys;
  unsigned seeds = 1;  // seeds 1 .. seeds
  unsigned jobs = 1;
  std::filesystem::path out;
  std::filesystem::path server;  // the ascari-server executable
  std::chrono::seconds timeout{600};
  std::vector<std::string> server_flags;  // passed on to every run, e.g. --duration 30
  std::vector<SweepPlot> plots;
  // Instead of running: one shell command per run not yet done, written to this file, for a
  // cluster's scheduler (a Slurm job array, GNU parallel --sshlogin); see docs/experiments.md.
  std::filesystem::path emit_commands;
  bool collect_only = false;  // run nothing: the table and plots of the runs done so far
};

struct SweepSummary {
  std::size_t runs = 0, done = 0, skipped = 0, failed = 0, emitted = 0;
  std::filesystem::path csv;
  std::vector<std::filesystem::path> plots;
};

// Writes OUT/runs/NNNN/{config.yaml,seed,stats.json,status,log.txt}, OUT/results.csv and the
// plots (with emit_commands: the runs' configs and the command file only).
// Throws std::runtime_error for what stops the whole sweep (a config that does not load, a
// key that is not in it, an output folder that cannot be written); a run that fails is a row.
SweepSummary run_sweep(const SweepOptions& options, const std::function<void(const std::string&)>& progress);

}  // namespace ascari

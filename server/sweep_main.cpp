// ascari-sweep: runs a config over the cross product of values and seeds. docs/experiments.md
#include "sweep.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"ASCARI experiment sweeps: the cross product of config values x seeds, each run an ascari-server process, "
               "in parallel; one CSV row per run, and plots."};
  ascari::SweepOptions o;
  std::vector<std::string> sets, plots;
  std::string config, out;
  double timeout = 600;
  app.add_option("CONFIG", config, "world config (YAML)")->required()->check(CLI::ExistingFile);
  app.add_option("--set", sets, "KEY=v1,v2,...: a config key under WORLD by path (COMMUNICATION.1.probability, AGENTS.0.COUNT, N) "
                                "and its values; repeat for a cross product");
  app.add_option("--seeds", o.seeds, "run each combination with seeds 1..N")->default_str("1")->check(CLI::PositiveNumber);
  app.add_option("--jobs", o.jobs, "runs at once")->default_str("1")->check(CLI::PositiveNumber);
  app.add_option("--out", out, "output folder (results.csv, runs/, plots); a sweep run again there skips the runs done")->required();
  app.add_option("--timeout", timeout, "seconds a run may take before it is killed and recorded as failed")->default_str("600");
  app.add_option("--plot", plots, "METRIC:KEY: a plot of a results.csv column against a swept key (PNG and SVG)");
  std::string emit;
  app.add_option("--emit-commands", emit, "run nothing; write one shell command per run not yet done to this file, for a cluster's "
                                          "scheduler (Slurm job array, GNU parallel --sshlogin); run the sweep again to collect");
  app.add_flag("--collect", o.collect_only, "run nothing; write results.csv and the plots of the runs done so far (the others: failed)");
  app.add_option("--server-flags", o.server_flags, "flags passed to every ascari-server run, e.g. --server-flags=--duration,30")
      ->delimiter(',');
  try {
    app.parse(argc, argv);
    for (const std::string& s : sets) o.keys.push_back(ascari::parse_sweep_key(s));
    for (const std::string& p : plots) o.plots.push_back(ascari::parse_sweep_plot(p));
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "ascari-sweep: " << e.what() << "\n";
    return 2;
  }
  o.config = config;
  o.out = out;
  o.emit_commands = emit;
  o.timeout = std::chrono::seconds(static_cast<long long>(timeout));
  o.server = std::filesystem::canonical("/proc/self/exe").parent_path() / "ascari-server";
  try {
    const ascari::SweepSummary s = ascari::run_sweep(o, [](const std::string& line) { std::cerr << line << std::flush; });
    if (!o.emit_commands.empty()) {
      std::cerr << s.emitted << " of " << s.runs << " runs to do (" << s.skipped << " done before): one command per line in " << emit
                << "; run them, then this sweep again (or with --collect) for results.csv\n";
      return 0;
    }
    std::cerr << s.runs << " runs (" << s.done << " run now, " << s.skipped << " done before, " << s.failed << " failed): " << s.csv.string()
              << "\n";
    for (const auto& p : s.plots) std::cerr << "plot: " << p.string() << "\n";
    return s.failed ? 1 : 0;
  } catch (const std::exception& e) {
    std::cerr << "ascari-sweep: " << e.what() << "\n";
    return 2;
  }
}

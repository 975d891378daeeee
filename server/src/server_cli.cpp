#include "server_cli.hpp"

#include "engine.hpp"
#include "simulation_run.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <iostream>

namespace ascari {

namespace {

std::atomic<bool> stop_requested{false};
extern "C" void request_stop(int) { stop_requested.store(true); }

void print_plugins(PluginLoader& loader) {
  std::vector<std::string> problems;
  const auto libraries = loader.discover(problems);
  std::cout << "Plugins found in:";
  for (const auto& dir : loader.search_path()) std::cout << " " << dir.string();
  std::cout << "\n";
  for (const auto& library : libraries) {
    const PluginDescription& d = library->description();
    std::cout << fmt::format("\n{} {} ({})  {}\n  {}\n", d.name, d.version, kind_name(library->kind()), library->path().string(),
                             d.description);
    for (const ParameterDescription& p : d.parameters)
      std::cout << fmt::format("    {:<16} {:<14} {}\n", p.name, p.default_value.empty() ? "(required)" : "= " + p.default_value,
                               p.help);
  }
  for (const std::string& p : problems) std::cout << "\nnot loadable: " << p << "\n";
}

struct Flags {
  std::string config;
  std::optional<double> duration;
  std::string rtf = "max";
  std::optional<std::uint64_t> seed;
  std::string record;
  std::string stats;
  unsigned threads = 0;
  bool quiet = false;
  bool check = false;
  bool list_plugins = false;
};

double parse_rtf(const std::string& text) {
  if (text == "max") return 0;
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !(x > 0)) throw CLI::ValidationError("--rtf", "expected a positive number or 'max', got '" + text + "'");
  return x;
}

int run(const Flags& flags, double rtf) {
  const WorldConfig world = load_world_file(flags.config, LoadOverrides{flags.seed});
  for (const std::string& w : world.warnings) std::cerr << w << "\n";
  PluginLoader plugins(default_plugin_path(world.directory));
  Engine engine(world, plugins, flags.threads);
  if (flags.check) {
    std::cout << fmt::format("{}: OK ({} agents, {} behaviours, time step {} s)\n", flags.config, world.agents.size(),
                             world.behaviors.size(), world.time_step);
    return 0;
  }
  RunOptions options;
  options.duration = flags.duration;
  options.real_time_factor = rtf;
  options.record = flags.record;
  options.progress = !flags.quiet && isatty(STDERR_FILENO);
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  const RunSummary summary = run_simulation(engine, options, stop_requested, std::cerr);
  if (!flags.stats.empty()) write_stats_json(flags.stats, summary);
  if (!flags.quiet) std::cout << summary_text(summary) << "\n";
  if (!summary.failure.empty()) {
    std::cerr << "ascari-server: error: " << summary.failure << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int server_main(int argc, char** argv) {
  CLI::App app{"ASCARI simulation server: runs the world described by CONFIG."};
  Flags flags;
  app.add_option("CONFIG", flags.config, "world config (YAML)");
  app.add_option("--duration", flags.duration, "simulated seconds to run (overrides DURATION)")->check(CLI::PositiveNumber);
  app.add_option("--rtf", flags.rtf, "real-time factor: 1 paces to the wall clock, 10 runs ten times faster, max flat out")
      ->default_str("max");
  app.add_option("--seed", flags.seed, "random seed (overrides SEED)");
  app.add_option("--record", flags.record, "write states to this CSV file");
  app.add_option("--stats", flags.stats, "write the run's summary to this JSON file");
  app.add_option("--threads", flags.threads, "worker threads for control laws and integration (0: automatic)")->default_str("0");
  app.add_flag("--quiet", flags.quiet, "no progress line and no summary");
  app.add_flag("--check", flags.check, "validate the config and its plugins, then exit");
  app.add_flag("--list-plugins", flags.list_plugins, "list every bundled and found plugin with its parameters");
  app.set_version_flag("--version", fmt::format("ascari-server {} (plugin ABI {})", ASCARI_VERSION, ASCARI_PLUGIN_ABI_VERSION));

  double rtf = 0;
  try {
    app.parse(argc, argv);
    rtf = parse_rtf(flags.rtf);
    if (!flags.list_plugins && flags.config.empty()) throw CLI::RequiredError("CONFIG");
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }

  try {
    if (flags.list_plugins) {
      PluginLoader plugins(default_plugin_path(flags.config.empty() ? std::filesystem::path()
                                                                    : std::filesystem::absolute(flags.config).parent_path()));
      print_plugins(plugins);
      return 0;
    }
    return run(flags, rtf);
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const ControlLawError& e) {
    std::cerr << "ascari-server: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "ascari-server: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace ascari

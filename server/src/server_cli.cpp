#include "server_cli.hpp"

#include "agent_server.hpp"
#include "digest.hpp"
#include "engine.hpp"
#include "simulation_run.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>

namespace ascari {

namespace {

std::atomic<bool> stop_requested{false};
extern "C" void request_stop(int) { stop_requested.store(true); }

void log_line(const std::string& line) { std::cerr << "ascari-server: " << line << "\n"; }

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
  // agent processes
  std::string bind = "127.0.0.1";
  std::optional<std::uint16_t> port;
  std::string port_file;
  std::string process_agents;
  std::optional<std::string> on_agent_failure;
  double connect_timeout = 30;
  double step_timeout = 2;
  std::string token;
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

std::vector<bool> remote_agents(const WorldConfig& world, const std::string& override_list) {
  try {
    return process_agents(world, override_list);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--process-agents", e.what());
  }
}

NetworkOptions network_options(const Flags& flags, const WorldConfig& world) {
  NetworkOptions n;
  n.bind = flags.bind;
  n.port = flags.port.value_or(n.port);
  n.token = flags.token;
  n.connect_timeout = std::chrono::milliseconds(static_cast<long long>(flags.connect_timeout * 1000));
  n.step_timeout = std::chrono::milliseconds(static_cast<long long>(flags.step_timeout * 1000));
  n.on_agent_failure = world.on_agent_failure == "freeze" ? FailurePolicy::freeze : FailurePolicy::stop;
  if (flags.on_agent_failure) n.on_agent_failure = *flags.on_agent_failure == "freeze" ? FailurePolicy::freeze : FailurePolicy::stop;
  return n;
}

// Listens for agent processes (and, later, observers). A world without agent processes runs
// without a port when the default one is taken.
std::unique_ptr<AgentServer> listen(const Flags& flags, const WorldConfig& world, Engine& engine, const std::vector<bool>& remote) {
  const bool needed = std::find(remote.begin(), remote.end(), true) != remote.end();
  std::unique_ptr<AgentServer> server;
  try {
    server = std::make_unique<AgentServer>(engine.database(), remote, file_digest(flags.config), world.seed,
                                           network_options(flags, world), log_line);
  } catch (const std::runtime_error& e) {
    if (needed || flags.port) throw;
    if (!flags.quiet) log_line(std::string(e.what()) + "; running without a port");
    return nullptr;
  }
  if (needed || flags.port) log_line(fmt::format("listening on {}:{}", flags.bind, server->port()));
  if (!flags.port_file.empty()) {
    // Written whole and renamed, so that a reader never sees half a number.
    const std::string partial = flags.port_file + ".partial";
    std::ofstream(partial) << server->port() << "\n";
    std::error_code ec;
    std::filesystem::rename(partial, flags.port_file, ec);
    if (ec) throw std::runtime_error("cannot write the port file " + flags.port_file + ": " + ec.message());
  }
  if (needed) {
    std::size_t count = static_cast<std::size_t>(std::count(remote.begin(), remote.end(), true));
    log_line(fmt::format("waiting for {} agent{} in agent processes", count, count == 1 ? "" : "s"));
    try {
      server->wait_for_agents();
    } catch (const std::exception& e) {
      server->shutdown(e.what(), true);  // the agents that did connect learn why
      throw;
    }
  }
  return server;
}

int run(const Flags& flags, double rtf) {
  const WorldConfig world = load_world_file(flags.config, LoadOverrides{flags.seed});
  for (const std::string& w : world.warnings) std::cerr << w << "\n";
  PluginLoader plugins(default_plugin_path(world.directory));
  const std::vector<bool> remote = remote_agents(world, flags.process_agents);
  Engine engine(world, plugins, flags.threads, remote);
  if (flags.check) {
    std::cout << fmt::format("{}: OK ({} agents, {} behaviours, time step {} s)\n", flags.config, world.agents.size(),
                             world.behaviors.size(), world.time_step);
    return 0;
  }
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  std::signal(SIGPIPE, SIG_IGN);
  const std::unique_ptr<AgentServer> server = listen(flags, world, engine, remote);
  if (server) engine.attach(server.get());

  RunOptions options;
  options.duration = flags.duration;
  options.real_time_factor = rtf;
  options.record = flags.record;
  options.progress = !flags.quiet && isatty(STDERR_FILENO);
  const RunSummary summary = run_simulation(engine, options, stop_requested, std::cerr);
  if (server)
    server->shutdown(summary.failure.empty() ? (summary.interrupted ? "interrupted" : "finished") : summary.failure,
                     !summary.failure.empty());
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
  if (const char* token = std::getenv("ASCARI_TOKEN")) flags.token = token;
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
  app.add_option("--bind", flags.bind, "address to listen on for agent processes")->default_str("127.0.0.1");
  app.add_option("--port", flags.port, "TCP port to listen on (default 7450; 0 takes a free port and prints it)");
  app.add_option("--port-file", flags.port_file, "write the port listened on to this file");
  app.add_option("--process-agents", flags.process_agents,
                 "which agents run in agent processes: all, none, or NAME,... (overrides the config's PROCESS)");
  app.add_option("--on-agent-failure", flags.on_agent_failure, "when an agent process dies or hangs: stop or freeze")
      ->check(CLI::IsMember({"stop", "freeze"}));
  app.add_option("--connect-timeout", flags.connect_timeout, "seconds to wait for every agent process to connect")
      ->default_str("30")
      ->check(CLI::PositiveNumber);
  app.add_option("--step-timeout", flags.step_timeout, "seconds an agent process may take to answer a step")
      ->default_str("2")
      ->check(CLI::PositiveNumber);
  app.add_option("--token", flags.token, "shared token agent processes must present (default: $ASCARI_TOKEN)");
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
  } catch (const CLI::ValidationError& e) {
    std::cerr << "ascari-server: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "ascari-server: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace ascari

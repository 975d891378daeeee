#include "server_cli.hpp"

#include "agent_server.hpp"
#include "digest.hpp"
#include "engine.hpp"
#include "observer_server.hpp"
#include "observer_world.hpp"
#include "real_agents.hpp"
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
  std::string trace;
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
  // observers and the control channel
  std::optional<std::uint16_t> observer_port;
  std::string observer_port_file;
  bool paused = false;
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

// Written whole and renamed, so that a reader never sees half a number.
void write_port_file(const std::string& file, std::uint16_t port) {
  const std::string partial = file + ".partial";
  std::ofstream(partial) << port << "\n";
  std::error_code ec;
  std::filesystem::rename(partial, file, ec);
  if (ec) throw std::runtime_error("cannot write the port file " + file + ": " + ec.message());
}

bool has_real_agents(const WorldConfig& world) {
  return std::any_of(world.agents.begin(), world.agents.end(), [](const AgentConfig& a) { return !a.simulated; });
}

// Real agents live by the wall clock: a world with them runs in real time unless told otherwise.
double real_time_factor(const Flags& flags, std::optional<double> asked, const WorldConfig& world) {
  if (!has_real_agents(world)) return asked.value_or(0);
  if (!asked) {
    if (!flags.quiet) log_line("real agents in the world: running in real time (--rtf 1)");
    return 1;
  }
  if (*asked != 1)
    log_line("warning: --rtf " + flags.rtf +
             " in a world with real agents: they run in real time, so their clock and the simulation's drift apart");
  return *asked;
}

// Listens for agent processes, and for real agents on the UDP port of the same number. A world
// with neither runs without a port when the default one is taken.
std::unique_ptr<AgentServer> listen(const Flags& flags, const WorldConfig& world, Engine& engine, const std::vector<bool>& remote,
                                    std::unique_ptr<RealAgents>& real) {
  const bool needed = std::find(remote.begin(), remote.end(), true) != remote.end() || has_real_agents(world);
  std::unique_ptr<AgentServer> server;
  try {
    for (int attempt = 1; !server; ++attempt) {
      server = std::make_unique<AgentServer>(engine.database(), remote, file_digest(flags.config), world.seed,
                                             network_options(flags, world), log_line);
      if (!has_real_agents(world)) break;
      try {
        real = std::make_unique<RealAgents>(world, engine.directory(), flags.bind, server->port(), log_line);
      } catch (const RealAgents::PortTaken&) {
        // With --port 0 the UDP port of the free TCP port's number may be taken: take another.
        if (flags.port != 0 || attempt == 5) throw;
        server.reset();
      }
    }
  } catch (const std::runtime_error& e) {
    if (needed || flags.port) throw;
    if (!flags.quiet) log_line(std::string(e.what()) + "; running without a port");
    return nullptr;
  }
  if (needed || flags.port) log_line(fmt::format("listening on {}:{}", flags.bind, server->port()));
  if (!flags.port_file.empty()) write_port_file(flags.port_file, server->port());
  if (server->active()) {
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

// Listens for observers and control connections; like the agent port, the default one may
// be taken by another server, and the run then goes on without.
std::unique_ptr<ObserverServer> listen_for_observers(const Flags& flags, observer::World description, RunControl& control) {
  const bool asked = flags.observer_port || !flags.observer_port_file.empty() || flags.paused;
  ObserverOptions options;
  options.bind = flags.bind;
  options.port = flags.observer_port.value_or(options.port);
  options.token = flags.token;
  options.events_kept_anyway = !flags.trace.empty();
  std::unique_ptr<ObserverServer> observers;
  try {
    observers = std::make_unique<ObserverServer>(std::move(description), control, options, log_line);
  } catch (const std::runtime_error& e) {
    if (asked) throw;
    if (!flags.quiet) log_line(std::string(e.what()) + "; running without observers");
    return nullptr;
  }
  if (asked) log_line(fmt::format("observers and control on {}:{}", flags.bind, observers->port()));
  if (!flags.observer_port_file.empty()) write_port_file(flags.observer_port_file, observers->port());
  return observers;
}

int run(const Flags& flags, std::optional<double> asked_rtf) {
  const WorldConfig world = load_world_file(flags.config, LoadOverrides{flags.seed});
  for (const std::string& w : world.warnings) std::cerr << w << "\n";
  PluginLoader plugins(default_plugin_path(world.directory));
  const std::vector<bool> remote = remote_agents(world, flags.process_agents);
  Engine engine(world, plugins, flags.threads, remote);
  observer::World description = describe_world(world, remote);  // checks BOUNDS
  if (flags.check) {
    std::cout << fmt::format("{}: OK ({} agents, {} behaviours, time step {} s)\n", flags.config, world.agents.size(),
                             world.behaviors.size(), world.time_step);
    return 0;
  }
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  std::signal(SIGPIPE, SIG_IGN);
  const double rtf = real_time_factor(flags, asked_rtf, world);
  RunControl control(rtf, flags.paused);
  const std::unique_ptr<ObserverServer> observers = listen_for_observers(flags, std::move(description), control);
  std::unique_ptr<RealAgents> real;
  const std::unique_ptr<AgentServer> server = listen(flags, world, engine, remote, real);
  if (server) engine.attach(server.get());
  if (real) engine.attach(real.get());

  RunOptions options;
  options.duration = flags.duration;
  options.real_time_factor = rtf;
  options.record = flags.record;
  options.trace = flags.trace;
  options.progress = !flags.quiet && isatty(STDERR_FILENO);
  options.control = &control;
  options.listener = observers.get();
  const RunSummary summary = run_simulation(engine, options, stop_requested, std::cerr);
  const std::string ending = summary.failure.empty() ? (summary.interrupted ? "interrupted" : "finished") : summary.failure;
  if (server) server->shutdown(ending, !summary.failure.empty());
  if (observers) observers->finish(engine, ending, !summary.failure.empty());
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
  app.add_option("--rtf", flags.rtf,
                 "real-time factor: 1 paces to the wall clock, 10 runs ten times faster, max flat out (default: max; 1 with real agents)")
      ->default_str("max");
  app.add_option("--seed", flags.seed, "random seed (overrides SEED)");
  app.add_option("--record", flags.record, "write states to this CSV file");
  app.add_option("--trace", flags.trace, "write one CSV line per message sent, delivered or dropped to this file (ascari-trace sums it up)");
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
  app.add_option("--token", flags.token, "shared token agent processes and observers must present (default: $ASCARI_TOKEN)");
  app.add_option("--observer-port", flags.observer_port,
                 "TCP port for viewers and the control channel (default 7451; 0 takes a free port)");
  app.add_option("--observer-port-file", flags.observer_port_file, "write the observer port to this file");
  app.add_flag("--paused", flags.paused, "start paused; resume, step or change speed through the control channel");
  app.set_version_flag("--version", fmt::format("ascari-server {} (plugin ABI {})", ASCARI_VERSION, ASCARI_PLUGIN_ABI_VERSION));

  std::optional<double> rtf;  // not given: flat out, or real time with real agents
  try {
    app.parse(argc, argv);
    if (app.count("--rtf") > 0) rtf = parse_rtf(flags.rtf);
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

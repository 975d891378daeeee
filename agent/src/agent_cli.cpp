#include "agent_cli.hpp"

#include "agent_process.hpp"
#include "endpoint.hpp"
#include "real_agent.hpp"
#include "name_list.hpp"

#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <iostream>

namespace ascari {

namespace {

// "host:port", "host" or ":port"; [v6]:port too.
void parse_server(const std::string& text, AgentProcessOptions& options) {
  const EndpointText parts = split_endpoint(text);
  if (!text.empty() && text.front() == '[' && text.find(']') == std::string::npos)
    throw CLI::ValidationError("--server", "missing ']' in '" + text + "'");
  if (!parts.host.empty()) options.host = parts.host;
  if (!parts.port.empty()) {
    const std::optional<std::uint16_t> port = parse_port(parts.port);
    if (!port) throw CLI::ValidationError("--server", "bad port '" + parts.port + "' in '" + text + "'");
    options.port = *port;
  }
}

std::atomic<bool> stop_requested{false};

// A real agent runs alone in its process, in real time, until its duration or a signal.
int run_real_agent(const std::string& config, const std::vector<std::string>& names, RealAgentOptions options, bool quiet) {
  const WorldConfig world = load_world_file(config);
  const AgentConfig& agent = find_agent(world, names.front(), config);
  if (names.size() != 1)
    throw ConfigError({config, 0, 0}, "--agent: '" + agent.name + "' is a real agent (SIMULATED: 0): it runs alone in its process");
  const std::string prefix = "ascari-agent " + agent.name + ": ";
  RealAgent real(world, agent, std::move(options), [&](const std::string& line) {
    if (!quiet) std::cerr << prefix << line << "\n";
  });
  if (!quiet) std::cerr << prefix << "real agent, receiving messages at UDP port " << real.port() << "\n";
  std::signal(SIGINT, [](int) { stop_requested = true; });
  std::signal(SIGTERM, [](int) { stop_requested = true; });
  const RealAgentSummary s = real.run(stop_requested);
  if (!quiet)
    std::cerr << prefix << s.steps << " control steps (" << s.late_steps << " late), " << s.sent << " messages sent, " << s.received
              << " received, " << s.refused << " datagrams refused\n";
  return 0;
}

}  // namespace

int agent_main(int argc, char** argv) {
  CLI::App app{"ASCARI agent process: runs the control laws of the named agents of CONFIG, connected to ascari-server; "
               "a real agent (SIMULATED: 0) runs in real time on its robot, with or without a server."};
  std::string config, agents, server = "127.0.0.1:7450", record;
  std::string token = std::getenv("ASCARI_TOKEN") ? std::getenv("ASCARI_TOKEN") : "";
  double connect_timeout = 30, duration = 0;
  bool quiet = false;
  app.add_option("CONFIG", config, "world config (YAML), the same file as the server's")->required();
  app.add_option("--agent", agents, "the agent (or comma-separated agents) this process runs")->required();
  app.add_option("--server", server, "the server's HOST:PORT (a real agent uses a server only when this is given)")
      ->default_str("127.0.0.1:7450");
  app.add_option("--token", token, "shared token the server requires (default: $ASCARI_TOKEN)");
  app.add_option("--connect-timeout", connect_timeout, "seconds to keep trying to reach the server")
      ->default_str("30")
      ->check(CLI::PositiveNumber);
  app.add_option("--duration", duration, "real agent: seconds to run (default: until SIGINT or SIGTERM)")->check(CLI::PositiveNumber);
  app.add_option("--record", record, "real agent: CSV of t, its states and its commands at each control step");
  app.add_flag("--quiet", quiet, "no progress messages");
  AgentProcessOptions options;
  try {
    app.parse(argc, argv);
    parse_server(server, options);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  options.token = token;
  options.connect_timeout = std::chrono::milliseconds(static_cast<long long>(connect_timeout * 1000));
  const std::vector<std::string> names = split_list(agents, ',');
  const std::string prefix = "ascari-agent " + agents + ": ";
  std::signal(SIGPIPE, SIG_IGN);  // a vanished server is an error to report, not a silent death
  try {
    AgentProcess process(config, names, options, [&](const std::string& line) {
      if (!quiet) std::cerr << prefix << line << "\n";
    });
    if (process.hosts_real_agent()) {
      RealAgentOptions real;
      if (app.count("--server")) real.server = options.host + ":" + std::to_string(options.port);
      if (duration > 0) real.duration = duration;
      real.record = record;
      return run_real_agent(config, names, std::move(real), quiet);
    }
    process.run();
    return 0;
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << prefix << "error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace ascari

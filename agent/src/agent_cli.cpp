#include "agent_cli.hpp"

#include "agent_process.hpp"
#include "endpoint.hpp"
#include "name_list.hpp"

#include <CLI/CLI.hpp>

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

}  // namespace

int agent_main(int argc, char** argv) {
  CLI::App app{"ASCARI agent process: runs the control laws of the named agents of CONFIG, connected to ascari-server."};
  std::string config, agents, server = "127.0.0.1:7450";
  std::string token = std::getenv("ASCARI_TOKEN") ? std::getenv("ASCARI_TOKEN") : "";
  double connect_timeout = 30;
  bool quiet = false;
  app.add_option("CONFIG", config, "world config (YAML), the same file as the server's")->required();
  app.add_option("--agent", agents, "the agent (or comma-separated agents) this process runs")->required();
  app.add_option("--server", server, "the server's HOST:PORT")->default_str("127.0.0.1:7450");
  app.add_option("--token", token, "shared token the server requires (default: $ASCARI_TOKEN)");
  app.add_option("--connect-timeout", connect_timeout, "seconds to keep trying to reach the server")
      ->default_str("30")
      ->check(CLI::PositiveNumber);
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
  const std::string prefix = "ascari-agent " + agents + ": ";
  std::signal(SIGPIPE, SIG_IGN);  // a vanished server is an error to report, not a silent death
  try {
    AgentProcess process(config, split_list(agents, ','), options, [&](const std::string& line) {
      if (!quiet) std::cerr << prefix << line << "\n";
    });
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

// The client loop of an agent process (the paper's Figure 5): connect to the server,
// handshake, then at each control step receive the states of the agents it hosts, run their
// control laws, and send the commands back. One process may host several agents; one frame
// per step carries all of them.
#pragma once

#include "control_law_host.hpp"

#include <chrono>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ascari {

struct AgentProcessOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 7450;
  std::string token;
  std::chrono::milliseconds connect_timeout{30000};
};

// The server refused us, went away, or spoke nonsense: what() says which, and where.
class AgentLinkError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class AgentProcess {
public:
  // Loads the config and checks the agent names (throws ConfigError).
  AgentProcess(const std::filesystem::path& config, std::vector<std::string> agents, AgentProcessOptions options,
               std::function<void(const std::string&)> log);
  ~AgentProcess();

  // Some of the named agents are real (SIMULATED: 0): they run as a RealAgent, not here.
  bool hosts_real_agent() const;
  // Runs until the server shuts the run down (returns normally) or something fails: throws
  // AgentLinkError, or ControlLawError after telling the server.
  void run();

private:
  struct Link;
  std::filesystem::path config_path_;
  std::vector<std::string> names_;
  AgentProcessOptions options_;
  std::function<void(const std::string&)> log_;
  WorldConfig world_;
  std::string digest_;
};

// The agent of that name; throws ConfigError (with a "did you mean") naming the config.
const AgentConfig& find_agent(const WorldConfig& world, const std::string& name, const std::filesystem::path& config);

}  // namespace ascari

// A real agent (SIMULATED: 0): the same control law as in simulation, run in real time at
// CONTROL_PERIOD on the robot's own computer. Its state comes from the robot (ROBOT: the
// serial driver's odometry) or, with no ROBOT, from the behaviour's dynamics integrated here
// (an emulated robot, to try a setup without hardware). Its messages go straight to the other
// real agents' ADDRESS, and through the server (when there is one) to the simulated agents;
// its state goes to the server at every control step.
#pragma once

#include "world.hpp"

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

namespace ascari {

struct RealAgentOptions {
  std::optional<std::string> server;  // HOST:PORT of ascari-server (its UDP port has the TCP port's number)
  std::optional<double> duration;     // seconds; none: until stopped
  std::filesystem::path record;       // CSV: t, then the agent's states and commands at each control step
};

struct RealAgentSummary {
  std::uint64_t steps = 0;
  std::uint64_t late_steps = 0;      // control steps that started more than a period late
  std::uint64_t sent = 0;            // send calls of the control law
  std::uint64_t datagrams_sent = 0;  // to peers and the server
  std::uint64_t received = 0;        // messages handed to the control law
  std::uint64_t refused = 0;         // datagrams that were not messages for this agent
  std::uint64_t undeliverable = 0;   // (message, real receiver without ADDRESS) pairs
};

class RealAgent {
public:
  // Loads the control law and opens the robot and the agent's address; throws ConfigError,
  // ControlLawError, SerialRobotError or std::runtime_error naming what failed.
  RealAgent(const WorldConfig& world, const AgentConfig& agent, RealAgentOptions options, std::function<void(const std::string&)> log);
  ~RealAgent();
  RealAgent(const RealAgent&) = delete;
  RealAgent& operator=(const RealAgent&) = delete;

  // Until the duration has passed or `stop` is set (then the robot is stopped); throws
  // ControlLawError (the robot stopped first) or SerialRobotError.
  RealAgentSummary run(const std::atomic<bool>& stop);
  std::uint16_t port() const;  // where it receives messages

private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
};

}  // namespace ascari

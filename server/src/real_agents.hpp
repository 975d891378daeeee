// The server's side of real agents (SIMULATED: 0), the paper's external robot state receiver.
// One UDP socket, the real-agent port, on the TCP listener's address and port number, served
// between steps on the engine's thread without waiting (docs/protocol.md, "Real agents: the
// UDP port"):
// - a state report becomes the agent's state in the database (the engine never integrates a
//   real agent); an agent that stops reporting for STATE_TIMEOUT seconds of wall time is lost,
//   keeps its last state, and is back with its next report;
// - a message datagram from a real agent becomes its outgoing message, which the router takes
//   through the channel chain to the simulated agents (real ones hear it from the agent itself);
// - what the router delivers to a real agent is sent as a message datagram to its ADDRESS.
// A datagram that is not right is counted and logged (the first of each kind from each source,
// then every 100th), never trusted: nothing a peer sends can stop the run or make the server hold on to it.
#pragma once

#include "remote_agents.hpp"

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ascari {

enum class RealAgentStatus : std::uint8_t { waiting, live, lost };  // waiting: no state report yet
const char* status_name(RealAgentStatus status);

struct RealAgentStats {
  std::size_t agent = 0;  // index in the database
  std::string name;
  RealAgentStatus status = RealAgentStatus::waiting;
  std::uint64_t reports_taken = 0;
  std::uint64_t reports_ignored = 0;  // older, by their time, than the last one taken
  std::uint64_t times_lost = 0;
  std::uint64_t messages_in = 0;     // message datagrams from it, handed to the router
  std::uint64_t messages_out = 0;    // deliveries sent to its ADDRESS
  std::uint64_t undeliverable = 0;   // deliveries not sent: no ADDRESS, too big for a datagram, a send error
};

struct RealAgentsStats {
  std::string port;          // HOST:PORT of the UDP socket
  std::uint64_t refused = 0;  // datagrams refused, whatever the reason
  std::map<std::string, std::uint64_t> refused_by_kind;  // "bad frame", "wrong type", "unknown agent", ...
  std::vector<RealAgentStats> agents;                    // the real agents, in database order
};

class RealAgents {
public:
  // The UDP port asked for is in use (by another program, or a TCP port's twin: see --port 0).
  class PortTaken : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
  };

  // Resolves every real agent's ADDRESS and binds UDP bind:port; throws PortTaken, or
  // std::runtime_error naming what else failed. `directory` must outlive this object.
  RealAgents(const WorldConfig& world, const AgentDirectory& directory, const std::string& bind, std::uint16_t port, LogSink log);
  ~RealAgents();
  RealAgents(const RealAgents&) = delete;
  RealAgents& operator=(const RealAgents&) = delete;

  // At the start of a step, after the router's deliveries: takes the datagrams that arrived,
  // notes the agents lost or back and, at a control step, sends the real agents' inboxes.
  void exchange(StateDatabase& database, std::vector<Mailbox>& mailboxes, TopicDirectory& topics, bool control_step);
  const RealAgentsStats& stats() const { return stats_; }

private:
  using Clock = std::chrono::steady_clock;
  struct Link;  // the socket and the agents' endpoints (Asio stays out of this header)
  struct Agent {
    double last_time = 0;     // the reporter's time of the last report taken
    Clock::time_point heard;  // when that report was taken
    bool said_still_waiting = false;
    bool said_no_address = false;
    std::uint64_t send_failures = 0;
  };

  void take(std::size_t size, StateDatabase& database, std::vector<Mailbox>& mailboxes, TopicDirectory& topics, Clock::time_point now);
  void take_report(std::size_t slot, std::size_t i, StateDatabase& database, Clock::time_point now);
  void watch(const StateDatabase& database, Clock::time_point now);
  void send(std::size_t slot, const IncomingMessage& message, const TopicDirectory& topics, std::uint64_t step);
  void refuse(const char* kind, const std::string& reason, std::uint64_t step);
  std::string source() const;  // of the datagram being taken

  const AgentDirectory* directory_;
  double timeout_;
  LogSink log_;
  std::unique_ptr<Link> link_;
  std::vector<std::int32_t> slot_;  // per agent of the world: its index in agents_, or -1 when simulated
  std::vector<Agent> agents_;       // aligned with stats_.agents
  RealAgentsStats stats_;
  std::map<std::string, std::uint64_t> refused_from_;  // per source and kind (bounded), for the log's rate limit
  bool started_ = false;
  Clock::time_point start_;
};

}  // namespace ascari

// The server's TCP side: listens for agent processes, runs the handshake, and performs the
// lockstep exchange of each control step — one state frame out to every agent process, one
// command frame back from each before the world is integrated. Everything runs on the
// engine's thread (Asio driven by run_one_until), so no lock sits on the step path.
// A peer that breaks the protocol loses its connection, never the server.
#pragma once

#include "frame_codec.hpp"
#include "remote_agents.hpp"

#include <boost/asio.hpp>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ascari {

enum class FailurePolicy { stop, freeze };

struct NetworkOptions {
  std::string bind = "127.0.0.1";
  std::uint16_t port = 7450;
  std::string token;  // empty: none required
  std::chrono::milliseconds connect_timeout{30000};
  std::chrono::milliseconds step_timeout{2000};
  std::chrono::milliseconds handshake_timeout{5000};
  FailurePolicy on_agent_failure = FailurePolicy::stop;
  std::uint32_t max_payload = wire::default_max_payload;
};

// An agent process failed and the policy is `stop`, or its control law failed.
class AgentProcessError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class AgentServer final : public RemoteAgents {
public:
  // remote[i]: agent i's control law runs in an agent process. Binds and listens at once;
  // throws std::runtime_error when the address cannot be bound.
  AgentServer(const StateDatabase& database, std::vector<bool> remote, std::string config_digest, std::uint64_t seed,
              const NetworkOptions& options, LogSink log);
  ~AgentServer() override;

  std::uint16_t port() const;
  bool active() const override;

  // Until every agent process has connected; throws AgentProcessError listing the missing
  // agents after the connect timeout.
  void wait_for_agents();
  // Sends each agent process its agents' states for step k.
  void send_states(const StateDatabase& database, std::vector<Mailbox>& mailboxes, const TopicDirectory& topics) override;
  // Waits for every command frame of step k and writes the commands into the database; an
  // agent process that disconnects or misses the step timeout is handled by the policy.
  void receive_commands(StateDatabase& database, std::vector<Mailbox>& mailboxes, TopicDirectory& topics) override;
  // Serves connections and handshakes between steps without blocking.
  const Publisher* published(std::size_t agent) const override { return published_[agent].get(); }
  void poll() override;
  // Tells every connected peer the run is over (failed: it ended with the error `reason`).
  void shutdown(const std::string& reason, bool failed);

private:
  class Session;
  void accept();
  void on_hello(Session& session, const wire::Hello& hello);
  void on_lost(Session& session, const std::string& reason);
  void refuse(Session& session, const std::vector<std::string>& agents, const std::string& reason);

  boost::asio::io_context io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  const StateDatabase* database_;
  std::vector<bool> remote_;
  std::string digest_;
  std::uint64_t seed_;
  NetworkOptions options_;
  LogSink log_;
  std::vector<std::shared_ptr<Session>> sessions_;        // every open connection
  std::vector<std::shared_ptr<Session>> agent_sessions_;  // the agent processes, fixed once started
  std::vector<Session*> owner_;  // per agent: the session hosting it, once connected
  bool started_ = false;
  std::uint64_t awaited_step_ = 0;
  std::size_t replies_missing_ = 0;
  std::vector<std::unique_ptr<Publisher>> published_;  // per agent, once it published something
  std::vector<std::size_t> lost_;  // agents whose process was lost since the last exchange
  std::optional<std::string> failure_;
};

}  // namespace ascari

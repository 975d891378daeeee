#include "agent_server.hpp"

#include "frame_buffer.hpp"
#include "mail_frames.hpp"

#include <ascari/plugin.hpp>

#include <fmt/format.h>

#include <algorithm>

namespace ascari {

namespace asio = boost::asio;
using asio::ip::tcp;
using Clock = std::chrono::steady_clock;

// One TCP connection: reads frames (header, then a payload whose size was checked first),
// hands them to the server, and sends frames synchronously — in lockstep at most one frame
// per direction is ever outstanding, so a send never waits for a slow reader.
class AgentServer::Session : public std::enable_shared_from_this<Session> {
public:
  Session(AgentServer& server, tcp::socket socket)
      : server_(server), socket_(std::move(socket)), timer_(server.io_), frames_(server.options_.max_payload) {
    boost::system::error_code ec;
    const tcp::endpoint remote = socket_.remote_endpoint(ec);
    peer_ = ec ? std::string("unknown peer") : remote.address().to_string() + ":" + std::to_string(remote.port());
    socket_.set_option(tcp::no_delay(true), ec);
  }

  void start() {
    timer_.expires_after(server_.options_.handshake_timeout);
    timer_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
      if (!ec && !self->welcomed_ && self->open()) self->close("no hello within the handshake timeout");
    });
    wait_readable();
  }

  template <class Payload>
  void send(wire::FrameType type, std::uint64_t step, const Payload& payload) {
    if (!open()) return;
    const std::span<const std::uint8_t> frame = encoder_.encode(type, 0, step, payload);
    boost::system::error_code ec;
    asio::write(socket_, asio::buffer(frame.data(), frame.size()), ec);
    if (ec) close("cannot send: " + ec.message());
  }

  void close(const std::string& reason) {
    if (!open()) return;
    boost::system::error_code ec;
    socket_.shutdown(tcp::socket::shutdown_both, ec);
    socket_.close(ec);
    timer_.cancel();
    server_.on_lost(*this, reason);
  }

  bool open() const { return socket_.is_open(); }
  const std::string& peer() const { return peer_; }
  std::string describe() const {
    if (agents_.empty()) return "connection from " + peer_;
    std::string names;
    for (std::size_t i : agents_) names += (names.empty() ? "" : ",") + server_.database_->agent(i).name;
    return "agent process " + names + " (" + peer_ + ")";
  }

  std::vector<std::size_t> agents_;  // database indices of the agents this process hosts
  bool welcomed_ = false;
  bool replied_ = true;
  wire::StepState state_out_;        // reused every step
  wire::StepCommands commands_in_;   // reused every step

private:
  // Waits until the socket is readable, then reads all it has in one go and handles every
  // whole frame in it.
  void wait_readable() {
    socket_.async_wait(tcp::socket::wait_read, [self = shared_from_this()](const boost::system::error_code& ec) {
      if (ec) return self->close("connection lost: " + ec.message());
      self->drain();
    });
  }

  void drain() {
    boost::system::error_code ec;
    socket_.non_blocking(true, ec);
    for (;;) {
      const std::span<std::uint8_t> room = frames_.space();
      const std::size_t n = socket_.read_some(asio::buffer(room.data(), room.size()), ec);
      if (ec == asio::error::would_block || ec == asio::error::try_again) break;
      if (ec) return close(ec == asio::error::eof ? "disconnected" : "connection lost: " + ec.message());
      frames_.filled(n);
      if (n < room.size()) break;
    }
    try {
      while (const std::optional<wire::Frame> frame = frames_.next()) {
        dispatch(*frame);
        if (!open()) return;
      }
    } catch (const wire::ProtocolError& e) {
      return close(std::string("protocol error: ") + e.what());
    }
    wait_readable();
  }

  void dispatch(const wire::Frame& frame) {
    using wire::FrameType;
    const FrameType type = frame.header.type;
    if (!welcomed_) {
      if (type != FrameType::hello)
        throw wire::ProtocolError(std::string("expected hello, got ") + wire::frame_type_name(type));
      wire::Hello hello;
      wire::decode_payload(frame.payload, hello);
      server_.on_hello(*this, hello);
      return;
    }
    if (type == FrameType::agent_failure) {
      wire::AgentFailure failure;
      wire::decode_payload(frame.payload, failure);
      if (!server_.failure_) server_.failure_ = failure.message;
      close("its control law failed");
      return;
    }
    if (type != FrameType::step_commands)
      throw wire::ProtocolError(std::string("unexpected ") + wire::frame_type_name(type) + " frame");
    if (replied_ || frame.header.step != server_.awaited_step_)
      throw wire::ProtocolError("commands for step " + std::to_string(frame.header.step) + " while step " +
                                std::to_string(server_.awaited_step_) + " was " + (replied_ ? "already answered" : "awaited"));
    wire::decode_payload(frame.payload, commands_in_);
    if (commands_in_.agents.size() != agents_.size())
      throw wire::ProtocolError("commands for " + std::to_string(commands_in_.agents.size()) + " agents, this process hosts " +
                                std::to_string(agents_.size()));
    for (std::size_t k = 0; k < agents_.size(); ++k) {
      const wire::AgentCommand& c = commands_in_.agents[k];
      const AgentInfo& info = server_.database_->agent(agents_[k]);
      if (c.agent != agents_[k] || c.command.size() != info.command_count)
        throw wire::ProtocolError("commands for agent id " + std::to_string(c.agent) + " with " + std::to_string(c.command.size()) +
                                  " values, expected agent " + info.name + " with " + std::to_string(info.command_count));
      for (const wire::Outgoing& m : c.outbox)
        for (std::uint32_t to : m.to)
          if (to >= server_.database_->size())
            throw wire::ProtocolError("a message from " + info.name + " to agent id " + std::to_string(to) + ", which does not exist");
    }
    replied_ = true;
    --server_.replies_missing_;
  }

  AgentServer& server_;
  tcp::socket socket_;
  asio::steady_timer timer_;
  std::string peer_;
  wire::FrameBuffer frames_;
  wire::FrameEncoder encoder_;
};

AgentServer::AgentServer(const StateDatabase& database, std::vector<bool> remote, std::string config_digest, std::uint64_t seed,
                         const NetworkOptions& options, LogSink log)
    : acceptor_(io_), database_(&database), remote_(std::move(remote)), digest_(std::move(config_digest)), seed_(seed),
      options_(options), log_(std::move(log)), owner_(database.size(), nullptr), published_(database.size()) {
  boost::system::error_code ec;
  const asio::ip::address address = asio::ip::make_address(options.bind, ec);
  if (ec) throw std::runtime_error("--bind: '" + options.bind + "' is not an IP address");
  const tcp::endpoint endpoint(address, options.port);
  acceptor_.open(endpoint.protocol());
  acceptor_.set_option(tcp::acceptor::reuse_address(true));
  acceptor_.bind(endpoint, ec);
  if (ec) throw std::runtime_error("cannot listen on " + options.bind + ":" + std::to_string(options.port) + ": " + ec.message());
  acceptor_.listen();
  accept();
}

AgentServer::~AgentServer() = default;

std::uint16_t AgentServer::port() const { return acceptor_.local_endpoint().port(); }

bool AgentServer::active() const { return std::find(remote_.begin(), remote_.end(), true) != remote_.end(); }

void AgentServer::accept() {
  acceptor_.async_accept([this](const boost::system::error_code& ec, tcp::socket socket) {
    if (ec) return;  // the acceptor closed
    auto session = std::make_shared<Session>(*this, std::move(socket));
    sessions_.push_back(session);
    session->start();
    accept();
  });
}

void AgentServer::refuse(Session& session, const std::vector<std::string>& agents, const std::string& reason) {
  session.send(wire::FrameType::refusal, 0, wire::Refusal{reason});
  std::string names;
  for (const std::string& n : agents) names += (names.empty() ? "" : ",") + n;
  log_("refused agent process " + (names.empty() ? "(no agents)" : names) + " (" + session.peer() + "): " + reason);
  session.close("refused");
}

void AgentServer::on_hello(Session& session, const wire::Hello& hello) {
  if (hello.role != "agent") return refuse(session, hello.agents, "unknown role '" + hello.role + "' (expected agent)");
  if (hello.plugin_abi != ASCARI_PLUGIN_ABI_VERSION)
    return refuse(session, hello.agents, "plugin ABI " + std::to_string(hello.plugin_abi) + ", the server has " + std::to_string(ASCARI_PLUGIN_ABI_VERSION));
  if (!options_.token.empty() && hello.token != options_.token) return refuse(session, hello.agents, "wrong or missing token");
  if (hello.config_digest != digest_)
    return refuse(session, hello.agents, "its config differs from the server's (digest " + hello.config_digest + ", server " + digest_ + ")");
  if (hello.agents.empty()) return refuse(session, hello.agents, "it names no agent");
  if (started_) return refuse(session, hello.agents, "the simulation has already started");
  std::vector<std::size_t> indices;
  for (const std::string& name : hello.agents) {
    const std::optional<std::size_t> i = database_->find(name);
    if (!i) return refuse(session, hello.agents, "unknown agent '" + name + "'");
    if (!database_->agent(*i).simulated)
      return refuse(session, hello.agents, "agent '" + name + "' is a real agent (SIMULATED: 0): it sends state reports to the UDP port, not in lockstep");
    if (!remote_[*i]) return refuse(session, hello.agents, "agent '" + name + "' runs as a thread of the server (PROCESS: thread)");
    if (owner_[*i] || std::find(indices.begin(), indices.end(), *i) != indices.end())
      return refuse(session, hello.agents, "agent '" + name + "' is already connected");
    indices.push_back(*i);
  }
  session.agents_ = indices;
  session.welcomed_ = true;
  wire::Welcome welcome{{}, seed_};
  for (std::size_t i : indices) {
    owner_[i] = &session;
    welcome.agent_ids.push_back(static_cast<std::uint32_t>(i));
    wire::AgentState& s = session.state_out_.agents.emplace_back();
    s.agent = static_cast<std::uint32_t>(i);
    s.state.resize(database_->agent(i).state_count);
  }
  session.send(wire::FrameType::welcome, 0, welcome);
  log_("connected " + session.describe());
}

void AgentServer::on_lost(Session& session, const std::string& reason) {
  const bool was_agent = session.welcomed_ && !session.agents_.empty();
  if (reason == "shutdown") {
    // The run is over: nothing was lost.
  } else if (!was_agent) {
    if (reason != "refused") log_("closed " + session.describe() + ": " + reason);
  } else {
    log_("lost " + session.describe() + " at step " + std::to_string(database_->step()) + ": " + reason);
    for (std::size_t i : session.agents_)
      if (owner_[i] == &session) owner_[i] = nullptr;
    if (!session.replied_) {
      session.replied_ = true;
      --replies_missing_;
    }
    if (started_) {
      for (std::size_t i : session.agents_) lost_.push_back(i);
    }
  }
  // Sessions are owned by their pending handlers; forget ours once it is closed.
  sessions_.erase(std::remove_if(sessions_.begin(), sessions_.end(), [&](const auto& s) { return s.get() == &session; }),
                  sessions_.end());
}

void AgentServer::wait_for_agents() {
  const auto deadline = Clock::now() + options_.connect_timeout;
  auto missing = [&] {
    std::vector<std::string> names;
    for (std::size_t i = 0; i < remote_.size(); ++i)
      if (remote_[i] && !owner_[i]) names.push_back(database_->agent(i).name);
    return names;
  };
  while (!missing().empty()) {
    if (io_.run_one_until(deadline) == 0 && Clock::now() >= deadline) {
      throw AgentProcessError(fmt::format("agent processes did not connect within {:g} s: {}",
                                          static_cast<double>(options_.connect_timeout.count()) / 1000.0, fmt::join(missing(), ", ")));
    }
  }
  started_ = true;
  for (const auto& session : sessions_)
    if (session->welcomed_ && !session->agents_.empty()) agent_sessions_.push_back(session);
}

void AgentServer::poll() { io_.poll(); }

void AgentServer::send_states(const StateDatabase& database, std::vector<Mailbox>& mailboxes, const TopicDirectory& topics) {
  awaited_step_ = database.step();
  replies_missing_ = 0;
  for (const auto& session : agent_sessions_) {
    if (!session->open()) continue;
    session->state_out_.time = database.time();
    for (std::size_t k = 0; k < session->agents_.size(); ++k) {
      const std::size_t i = session->agents_[k];
      wire::AgentState& out = session->state_out_.agents[k];
      const std::span<const double> x = database.state(i);
      std::copy(x.begin(), x.end(), out.state.begin());
      // Copied into the frame's reused deliveries: their buffers keep their capacity.
      const Inbox& inbox = mailboxes[i].inbox;
      out.inbox.resize(inbox.messages.size());
      for (std::size_t m = 0; m < inbox.messages.size(); ++m) to_frame(inbox.messages[m], topics, out.inbox[m]);
      mailboxes[i].inbox = {};
    }
    session->replied_ = false;
    ++replies_missing_;
    session->send(wire::FrameType::step_state, awaited_step_, session->state_out_);
  }
}

void AgentServer::receive_commands(StateDatabase& database, std::vector<Mailbox>& mailboxes, TopicDirectory& topics) {
  const auto deadline = Clock::now() + options_.step_timeout;
  while (replies_missing_ > 0 && !failure_) {
    if (io_.run_one_until(deadline) == 0 && Clock::now() >= deadline) {
      for (const auto& session : agent_sessions_)
        if (!session->replied_)
          session->close("no reply within the step timeout of " + std::to_string(options_.step_timeout.count()) + " ms");
    }
  }
  if (failure_) throw AgentProcessError(*failure_);
  for (const auto& session : agent_sessions_) {
    if (!session->open()) continue;
    for (std::size_t k = 0; k < session->agents_.size(); ++k) {
      wire::AgentCommand& in = session->commands_in_.agents[k];
      const std::size_t i = session->agents_[k];
      std::copy(in.command.begin(), in.command.end(), database.command(i).begin());
      Outbox& outbox = mailboxes[i].outbox;
      outbox.clear();
      for (wire::Outgoing& m : in.outbox) from_frame(m, topics, outbox.add());
      if (in.published.empty()) continue;
      if (!published_[i]) published_[i] = std::make_unique<Publisher>();
      try {
        apply(in.published, *published_[i]);
      } catch (const wire::ProtocolError& e) {
        throw AgentProcessError("agent '" + database.agent(i).name + "' (process) at step " + std::to_string(database.step()) +
                                ": published " + e.what());
      }
    }
  }
  std::vector<std::size_t> lost;
  lost.swap(lost_);
  for (std::size_t i : lost) {
    if (options_.on_agent_failure == FailurePolicy::stop)
      throw AgentProcessError("agent '" + database.agent(i).name + "' (process) was lost at step " + std::to_string(database.step()));
    database.freeze(i);
    log_("agent '" + database.agent(i).name + "' frozen from step " + std::to_string(database.step()) +
         " (ON_AGENT_FAILURE: freeze): last state kept, commands zero");
  }
}

void AgentServer::shutdown(const std::string& reason, bool failed) {
  for (const auto& session : std::vector<std::shared_ptr<Session>>(sessions_)) {
    session->send(wire::FrameType::shutdown, database_->step(), wire::Shutdown{reason, failed});
    session->close("shutdown");
  }
  boost::system::error_code ec;
  acceptor_.close(ec);
  io_.poll();
}

}  // namespace ascari

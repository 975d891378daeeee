#include "agent_process.hpp"

#include "digest.hpp"
#include "frame_buffer.hpp"
#include "frame_codec.hpp"
#include "mail_frames.hpp"
#include "publication.hpp"

#include <boost/asio.hpp>

#include <thread>

namespace ascari {

namespace asio = boost::asio;
using asio::ip::tcp;

// The connection to the server, blocking: an agent process has nothing else to do while it
// waits for its next step.
namespace {
// The server went away (exited, was killed, closed us): EOF or a reset, whichever the kernel saw.
[[noreturn]] void lost(const boost::system::error_code& ec) {
  if (ec == asio::error::eof || ec == asio::error::connection_reset || ec == asio::error::broken_pipe)
    throw AgentLinkError("the server closed the connection");
  throw AgentLinkError("lost the connection to the server: " + ec.message());
}
}  // namespace

struct AgentProcess::Link {
  asio::io_context io;
  tcp::socket socket{io};
  wire::FrameEncoder encoder;
  wire::FrameBuffer frames{wire::default_max_payload};

  template <class Payload>
  void send(wire::FrameType type, std::uint32_t sender, std::uint64_t step, const Payload& p) {
    const std::span<const std::uint8_t> frame = encoder.encode(type, sender, step, p);
    boost::system::error_code ec;
    asio::write(socket, asio::buffer(frame.data(), frame.size()), ec);
    if (ec) lost(ec);
  }

  // The next frame, reading as much as the socket has each time.
  wire::Frame receive() {
    for (;;) {
      try {
        if (std::optional<wire::Frame> frame = frames.next()) return *frame;
      } catch (const wire::ProtocolError& e) {
        throw AgentLinkError(std::string("the server broke the protocol: ") + e.what());
      }
      const std::span<std::uint8_t> room = frames.space();
      boost::system::error_code ec;
      const std::size_t n = socket.read_some(asio::buffer(room.data(), room.size()), ec);
      if (ec) lost(ec);
      frames.filled(n);
    }
  }

  template <class Payload>
  void decode(const wire::Frame& frame, Payload& out) {
    try {
      wire::decode_payload(frame.payload, out);
    } catch (const wire::ProtocolError& e) {
      throw AgentLinkError(std::string("the server broke the protocol: ") + e.what());
    }
  }
};

AgentProcess::AgentProcess(const std::filesystem::path& config, std::vector<std::string> agents, AgentProcessOptions options,
                           std::function<void(const std::string&)> log)
    : config_path_(config), names_(std::move(agents)), options_(std::move(options)), log_(std::move(log)),
      world_(load_world_file(config)), digest_(file_digest(config)) {
  if (names_.empty()) throw ConfigError({config.string(), 0, 0}, "--agent: no agent named");
  for (const std::string& name : names_) find_agent(world_, name, config);
}

const AgentConfig& find_agent(const WorldConfig& world, const std::string& name, const std::filesystem::path& config) {
  const auto it = std::find_if(world.agents.begin(), world.agents.end(), [&](const AgentConfig& a) { return a.name == name; });
  if (it != world.agents.end()) return *it;
  std::vector<std::string> all;
  for (const AgentConfig& a : world.agents) all.push_back(a.name);
  const std::string hint = closest_match(name, all);
  throw ConfigError({config.string(), 0, 0}, "no agent '" + name + "' in this config" + (hint.empty() ? "" : "; did you mean '" + hint + "'?"));
}

bool AgentProcess::hosts_real_agent() const {
  return std::any_of(names_.begin(), names_.end(), [&](const std::string& name) { return !find_agent(world_, name, config_path_).simulated; });
}

AgentProcess::~AgentProcess() = default;

void AgentProcess::run() {
  Link link;
  // The server may still be starting: retry until the connect timeout.
  const auto deadline = std::chrono::steady_clock::now() + options_.connect_timeout;
  for (;;) {
    boost::system::error_code ec;
    tcp::resolver resolver(link.io);
    const auto endpoints = resolver.resolve(options_.host, std::to_string(options_.port), ec);
    if (!ec) asio::connect(link.socket, endpoints, ec);
    if (!ec) break;
    if (std::chrono::steady_clock::now() >= deadline)
      throw AgentLinkError("cannot connect to the server at " + options_.host + ":" + std::to_string(options_.port) + ": " +
                           ec.message());
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  link.socket.set_option(tcp::no_delay(true));

  link.send(wire::FrameType::hello, 0, 0, wire::Hello{"agent", ASCARI_PLUGIN_ABI_VERSION, names_, digest_, options_.token});
  const wire::Frame reply = link.receive();
  if (reply.header.type == wire::FrameType::refusal) {
    wire::Refusal refusal;
    link.decode(reply, refusal);
    throw AgentLinkError("the server refused this agent process: " + refusal.reason);
  }
  if (reply.header.type != wire::FrameType::welcome)
    throw AgentLinkError(std::string("the server broke the protocol: expected welcome, got ") +
                         wire::frame_type_name(reply.header.type));
  wire::Welcome welcome;
  link.decode(reply, welcome);
  if (welcome.agent_ids.size() != names_.size()) throw AgentLinkError("the server broke the protocol: welcome for other agents");
  // The server's seed (it may come from --seed) decides rand() in the config: load it again.
  if (welcome.seed != world_.seed) world_ = load_world_file(config_path_, LoadOverrides{welcome.seed});

  PluginLoader plugins(default_plugin_path(world_.directory));
  const AgentDirectory directory(world_.sender_names);
  TopicDirectory topics;
  std::vector<Mailbox> mailboxes(names_.size());
  std::vector<InboxFiller> inboxes(names_.size());
  std::vector<std::unique_ptr<MailboxPort>> ports;
  std::vector<std::unique_ptr<ControlLawHost>> laws;
  std::vector<PublicationTracker> publications(names_.size());
  std::vector<std::size_t> state_counts;
  wire::StepCommands commands;
  for (std::size_t k = 0; k < names_.size(); ++k) {
    const auto a = std::find_if(world_.agents.begin(), world_.agents.end(), [&](const AgentConfig& c) { return c.name == names_[k]; });
    state_counts.push_back(world_.behaviors[a->behavior].states.size());
    ports.push_back(std::make_unique<MailboxPort>(directory, topics, welcome.agent_ids[k], mailboxes[k]));
    laws.push_back(a->controller.empty() ? nullptr : std::make_unique<ControlLawHost>(world_, *a, plugins, *ports[k]));
    commands.agents.push_back({welcome.agent_ids[k], std::vector<double>(world_.behaviors[a->behavior].commands.size(), 0.0), {}, {}});
  }
  const std::uint32_t sender = welcome.agent_ids.front();
  auto tell_failure = [&](const ControlLawError& e) {
    try {
      link.send(wire::FrameType::agent_failure, sender, e.step(), wire::AgentFailure{e.what()});
    } catch (const AgentLinkError&) {
      // The server is gone too; the failure is still reported here.
    }
  };
  try {
    for (auto& law : laws)
      if (law) law->init();
  } catch (const ControlLawError& e) {
    tell_failure(e);
    throw;
  }
  log_("connected to " + options_.host + ":" + std::to_string(options_.port));

  wire::StepState states;
  for (;;) {
    const wire::Frame frame = link.receive();
    const wire::FrameHeader& h = frame.header;
    if (h.type == wire::FrameType::shutdown) {
      wire::Shutdown shutdown;
      link.decode(frame, shutdown);
      for (auto& law : laws)
        if (law) law->destroy();
      if (shutdown.failed) throw AgentLinkError("the run ended with an error: " + shutdown.reason);
      log_("the run is over: " + shutdown.reason);
      return;
    }
    if (h.type != wire::FrameType::step_state)
      throw AgentLinkError(std::string("the server broke the protocol: unexpected ") + wire::frame_type_name(h.type) + " frame");
    link.decode(frame, states);
    if (states.agents.size() != laws.size()) throw AgentLinkError("the server broke the protocol: states for other agents");
    try {
      for (std::size_t k = 0; k < laws.size(); ++k) {
        if (states.agents[k].agent != commands.agents[k].agent || states.agents[k].state.size() != state_counts[k])
          throw AgentLinkError("the server broke the protocol: a state of the wrong agent or size");
        for (wire::Delivery& d : states.agents[k].inbox) from_frame(std::move(d), topics, directory, inboxes[k]);
        inboxes[k].hand_over(mailboxes[k]);
        const bool mail = !mailboxes[k].inbox.empty();
        ports[k]->accept();
        if (laws[k]) laws[k]->control(states.time, h.step, states.agents[k].state, commands.agents[k].command, mail);
        std::vector<wire::Outgoing>& sent = commands.agents[k].outbox;
        sent.resize(mailboxes[k].outbox.size());
        for (std::size_t m = 0; m < sent.size(); ++m) to_frame(mailboxes[k].outbox.begin()[m], topics, sent[m]);
        mailboxes[k].outbox.clear();
        if (laws[k]) publications[k].collect(*laws[k], commands.agents[k].published);
      }
    } catch (const ControlLawError& e) {
      tell_failure(e);
      throw;
    }
    link.send(wire::FrameType::step_commands, sender, h.step, commands);
  }
}

}  // namespace ascari

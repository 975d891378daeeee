#include "real_agents.hpp"

#include "endpoint.hpp"
#include "frame_codec.hpp"
#include "mail_frames.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

namespace ascari {

namespace asio = boost::asio;
using asio::ip::udp;

namespace {
// Per step, at most this many datagrams are taken: a flood delays itself (the rest waits in
// the kernel's bounded buffer, which drops what does not fit), never a step.
constexpr std::size_t max_datagrams_per_step = 1024;
// (source, kind of fault) pairs the log's rate limit tells apart; beyond, spoofed addresses
// share one count.
constexpr std::size_t max_sources = 256;

std::string text_of(const udp::endpoint& e) {
  const std::string host = e.address().to_string();
  return (e.address().is_v6() ? "[" + host + "]" : host) + ":" + std::to_string(e.port());
}

// The first of HOST:PORT's addresses that `protocol` can reach.
udp::endpoint resolve(const std::string& address, const udp& protocol, const std::string& agent) {
  const std::string what = "ADDRESS of agent '" + agent + "' (" + address + ")";
  const std::optional<Endpoint> parts = parse_endpoint(address);
  if (!parts) throw std::runtime_error(what + ": expected HOST:PORT");
  asio::io_context io;
  udp::resolver resolver(io);
  boost::system::error_code ec;
  const auto found = resolver.resolve(parts->host, std::to_string(parts->port), ec);
  if (ec) throw std::runtime_error(what + ": cannot resolve '" + parts->host + "': " + ec.message());
  for (const auto& entry : found)
    if (entry.endpoint().protocol() == protocol) return entry.endpoint();
  throw std::runtime_error(what + ": no " + (protocol == udp::v4() ? "IPv4" : "IPv6") + " address, and the real-agent port is " +
                           (protocol == udp::v4() ? "IPv4" : "IPv6") + " (see --bind)");
}
}  // namespace

const char* status_name(RealAgentStatus status) {
  switch (status) {
    case RealAgentStatus::waiting: return "waiting";
    case RealAgentStatus::live: return "live";
    case RealAgentStatus::lost: return "lost";
  }
  return "unknown";
}

struct RealAgents::Link {
  asio::io_context io;
  udp::socket socket{io};
  std::vector<std::optional<udp::endpoint>> addresses;  // per real agent; none without ADDRESS
  // One byte over the limit, so that a datagram too big for the protocol is seen as such.
  std::vector<std::uint8_t> datagram = std::vector<std::uint8_t>(wire::max_datagram_size + 1);
  udp::endpoint from;  // of the datagram being taken
  wire::StateReport report;
  wire::DirectMessage incoming, outgoing;
  wire::FrameEncoder encoder;
  bool said_receive_error = false;
};

RealAgents::RealAgents(const WorldConfig& world, const AgentDirectory& directory, const std::string& bind, std::uint16_t port,
                       LogSink log)
    : directory_(&directory), timeout_(world.state_timeout), log_(std::move(log)), link_(std::make_unique<Link>()),
      slot_(world.agents.size(), -1) {
  boost::system::error_code ec;
  const asio::ip::address address = asio::ip::make_address(bind, ec);
  if (ec) throw std::runtime_error("--bind: '" + bind + "' is not an IP address");
  const udp::endpoint local(address, port);
  stats_.port = text_of(local);
  std::string names;
  for (std::size_t i = 0; i < world.agents.size(); ++i) {
    const AgentConfig& a = world.agents[i];
    if (a.simulated) continue;
    slot_[i] = static_cast<std::int32_t>(agents_.size());
    agents_.emplace_back();
    stats_.agents.push_back({.agent = i, .name = a.name});
    link_->addresses.push_back(a.address.empty() ? std::nullopt : std::optional(resolve(a.address, local.protocol(), a.name)));
    names += (names.empty() ? "" : ", ") + a.name;
  }
  udp::socket& socket = link_->socket;
  socket.open(local.protocol(), ec);
  if (!ec) socket.bind(local, ec);
  if (ec == asio::error::address_in_use) throw PortTaken("cannot open the real-agent port, UDP " + stats_.port + ": " + ec.message());
  if (ec) throw std::runtime_error("cannot open the real-agent port, UDP " + stats_.port + ": " + ec.message());
  socket.non_blocking(true);
  // Datagrams wait there between two steps; the kernel caps the size asked for (rmem_max).
  socket.set_option(udp::socket::receive_buffer_size(1 << 20), ec);
  log_("real agents " + names + ": state reports and messages on UDP " + stats_.port);
}

RealAgents::~RealAgents() = default;

std::string RealAgents::source() const { return text_of(link_->from); }

void RealAgents::exchange(StateDatabase& database, std::vector<Mailbox>& mailboxes, TopicDirectory& topics, bool control_step) {
  const Clock::time_point now = Clock::now();
  if (!started_) {
    started_ = true;
    start_ = now;
  }
  Link& link = *link_;
  for (std::size_t n = 0; n < max_datagrams_per_step; ++n) {
    boost::system::error_code ec;
    const std::size_t size = link.socket.receive_from(asio::buffer(link.datagram), link.from, 0, ec);
    if (ec == asio::error::would_block || ec == asio::error::try_again) break;
    if (ec) {
      // Tried again at the next step; said once, not at every step it lasts.
      if (!link.said_receive_error)
        log_("the real-agent port UDP " + stats_.port + " cannot receive at step " + std::to_string(database.step()) + ": " + ec.message());
      link.said_receive_error = true;
      break;
    }
    take(size, database, mailboxes, topics, now);
  }
  watch(database, now);
  if (!control_step) return;
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
    Inbox& inbox = mailboxes[stats_.agents[slot].agent].inbox;
    for (const IncomingMessage& m : inbox.messages) send(slot, m, topics, database.step());
    inbox = {};
  }
}

void RealAgents::take(std::size_t size, StateDatabase& database, std::vector<Mailbox>& mailboxes, TopicDirectory& topics,
                      Clock::time_point now) {
  Link& link = *link_;
  const std::uint64_t step = database.step();
  const std::span<const std::uint8_t> datagram(link.datagram.data(), size);
  wire::FrameType type{};
  try {
    type = wire::decode_datagram(datagram).type;
    const std::span<const std::uint8_t> payload = datagram.subspan(wire::header_size);
    if (type == wire::FrameType::state_report) wire::decode_payload(payload, link.report);
    if (type == wire::FrameType::message) wire::decode_payload(payload, link.incoming);
  } catch (const wire::ProtocolError& e) {
    return refuse("bad frame", e.what(), step);
  }
  if (type != wire::FrameType::state_report && type != wire::FrameType::message)
    return refuse("wrong type", std::string("a ") + wire::frame_type_name(type) + " frame; this port takes state_report and message frames",
                  step);

  const std::string& name = type == wire::FrameType::state_report ? link.report.agent : link.incoming.sender;
  const char* what = type == wire::FrameType::state_report ? "a state report for" : "a message from";
  const std::uint32_t* id = directory_->find(name);
  if (!id) return refuse("unknown agent", fmt::format("{} '{}', who is not an agent of the world", what, name), step);
  if (slot_[*id] < 0)
    return refuse("simulated agent", fmt::format("{} '{}', a simulated agent (only real agents, SIMULATED: 0, use this port)", what, name),
                  step);
  const auto slot = static_cast<std::size_t>(slot_[*id]);
  if (type == wire::FrameType::state_report) return take_report(slot, *id, database, now);

  Outbox& outbox = mailboxes[*id].outbox;
  try {
    from_frame(link.incoming, topics, *directory_, outbox.add());
  } catch (const std::invalid_argument& e) {
    outbox.pop_back();
    return refuse("unknown receiver", fmt::format("a message from '{}' on topic '{}': {}", name, link.incoming.topic, e.what()), step);
  }
  ++stats_.agents[slot].messages_in;
}

void RealAgents::take_report(std::size_t slot, std::size_t i, StateDatabase& database, Clock::time_point now) {
  const wire::StateReport& report = link_->report;
  const std::span<double> state = database.state(i);
  const AgentInfo& info = database.agent(i);
  if (report.state.size() != state.size()) {
    return refuse("wrong state size",
                  fmt::format("a state report for '{}' with {} values; its behaviour has {} states ({})", info.name, report.state.size(),
                              state.size(), fmt::join(database.state_names(i), ", ")),
                  database.step());
  }
  const auto bad = std::find_if(report.state.begin(), report.state.end(), [](double x) { return !std::isfinite(x); });
  if (!std::isfinite(report.time) || bad != report.state.end()) {
    const std::string where =
        bad == report.state.end() ? "time" : "state '" + database.state_names(i)[static_cast<std::size_t>(bad - report.state.begin())] + "'";
    return refuse("non-finite value", fmt::format("a state report for '{}' with a non-finite {}", info.name, where), database.step());
  }
  Agent& a = agents_[slot];
  RealAgentStats& stats = stats_.agents[slot];
  // Datagrams may arrive out of order; but once lost, the agent's reporter may have restarted
  // with a new clock, so its next report is taken whatever its time.
  if (stats.status == RealAgentStatus::live && report.time < a.last_time) {
    ++stats.reports_ignored;
    return;
  }
  std::copy(report.state.begin(), report.state.end(), state.begin());
  if (stats.status == RealAgentStatus::waiting)
    log_(fmt::format("agent '{}': first state report, from {} (step {})", info.name, source(), database.step()));
  if (stats.status == RealAgentStatus::lost)
    log_(fmt::format("agent '{}' back: state reports resumed after {:.3f} s (step {})", info.name,
                     std::chrono::duration<double>(now - a.heard).count(), database.step()));
  stats.status = RealAgentStatus::live;
  ++stats.reports_taken;
  a.last_time = report.time;
  a.heard = now;
}

void RealAgents::watch(const StateDatabase& database, Clock::time_point now) {
  const auto timeout = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_));
  for (std::size_t slot = 0; slot < agents_.size(); ++slot) {
    Agent& a = agents_[slot];
    RealAgentStats& stats = stats_.agents[slot];
    if (stats.status == RealAgentStatus::live && now - a.heard > timeout) {
      stats.status = RealAgentStatus::lost;
      ++stats.times_lost;
      log_(fmt::format("agent '{}' lost: no state report for {:g} s (step {}); its last state is kept", stats.name, timeout_,
                       database.step()));
    } else if (stats.status == RealAgentStatus::waiting && !a.said_still_waiting && now - start_ > timeout) {
      a.said_still_waiting = true;
      log_(fmt::format("agent '{}': no state report in the first {:g} s (step {}); it stays at its INITIAL state until one comes",
                       stats.name, timeout_, database.step()));
    }
  }
}

void RealAgents::send(std::size_t slot, const IncomingMessage& message, const TopicDirectory& topics, std::uint64_t step) {
  Link& link = *link_;
  Agent& a = agents_[slot];
  RealAgentStats& stats = stats_.agents[slot];
  const std::optional<udp::endpoint>& to = link.addresses[slot];
  auto undeliverable = [&](const std::string& why) {
    ++stats.undeliverable;
    if (a.send_failures++ % 100 == 0)
      log_(fmt::format("a message from '{}' on topic '{}' to agent '{}' (step {}) was not delivered: {}{}", message.sender_name,
                       topics.name(message.topic), stats.name, step, why,
                       a.send_failures > 1 ? fmt::format(" ({} not delivered so far)", a.send_failures) : ""));
  };
  if (!to) {
    ++stats.undeliverable;
    if (!a.said_no_address)
      log_(fmt::format("agent '{}' has no ADDRESS: the messages simulated agents send it are not delivered (the first from '{}' on topic "
                       "'{}', step {}); they are counted as undeliverable",
                       stats.name, message.sender_name, topics.name(message.topic), step));
    a.said_no_address = true;
    return;
  }
  to_frame(message, static_cast<std::uint32_t>(stats.agent), topics, *directory_, link.outgoing);
  const std::span<const std::uint8_t> frame = link.encoder.encode(wire::FrameType::message, 0, step, link.outgoing);
  if (frame.size() > wire::max_datagram_size)
    return undeliverable(fmt::format("{} bytes do not fit in a datagram ({} bytes)", frame.size(), wire::max_datagram_size));
  // Sent or lost, as over the air: nothing listening at the ADDRESS is not seen here (an
  // unconnected socket is not told of ICMP errors), only what fails on this side is.
  boost::system::error_code ec;
  link.socket.send_to(asio::buffer(frame.data(), frame.size()), *to, 0, ec);
  if (ec) return undeliverable("cannot send to " + text_of(*to) + ": " + ec.message());
  ++stats.messages_out;
}

void RealAgents::refuse(const char* kind, const std::string& reason, std::uint64_t step) {
  ++stats_.refused;
  ++stats_.refused_by_kind[kind];
  std::string from = source();
  std::string key = from + " " + kind;
  if (refused_from_.size() >= max_sources && !refused_from_.contains(key)) key = from = "other sources";
  const std::uint64_t n = ++refused_from_[key];
  if (n % 100 != 1) return;
  log_(fmt::format("refused a datagram from {} (step {}): {}{}", from, step, reason,
                   n > 1 ? fmt::format(" ({} such from there so far; every 100th is logged)", n) : ""));
}

}  // namespace ascari

#include "direct_link.hpp"

#include "endpoint.hpp"

#include <boost/asio/ip/address.hpp>

#include <stdexcept>

namespace ascari {

namespace asio = boost::asio;
using asio::ip::udp;

UdpEndpoint resolve_udp(const std::string& host_port, const std::string& what) {
  const std::optional<Endpoint> e = parse_endpoint(host_port);
  if (!e) throw std::runtime_error(what + ": expected HOST:PORT, got '" + host_port + "'");
  boost::system::error_code ec;
  const std::string host = e->host == "localhost" ? "127.0.0.1" : e->host;
  const asio::ip::address address = asio::ip::make_address(host, ec);
  if (ec) throw std::runtime_error(what + ": '" + e->host + "' is not an IP address");
  return {address, e->port};
}

DirectLink::DirectLink(const std::string& local) : socket_(io_), datagram_(65536) {
  const UdpEndpoint at = local.empty() ? UdpEndpoint(udp::v4(), 0) : resolve_udp(local, "the agent's ADDRESS");
  boost::system::error_code ec;
  socket_.open(at.protocol(), ec);
  if (!ec) socket_.bind(at, ec);
  if (ec) throw std::runtime_error("cannot receive messages at " + (local.empty() ? std::string("a free UDP port") : local) + ": " + ec.message());
  socket_.non_blocking(true);
}

std::uint16_t DirectLink::port() const { return socket_.local_endpoint().port(); }

void DirectLink::send_bytes(const UdpEndpoint& to, std::span<const std::uint8_t> bytes) {
  boost::system::error_code ec;
  socket_.send_to(asio::buffer(bytes.data(), bytes.size()), to, 0, ec);
  // A datagram is sent or lost, as over the air: a full buffer or an unreachable peer is a
  // loss the control law already has to live with, not an error that stops the robot.
}

void DirectLink::receive(const std::function<void(wire::DirectMessage&)>& message,
                         const std::function<void(const UdpEndpoint& from, const std::string& reason)>& refused) {
  for (;;) {
    UdpEndpoint from;
    boost::system::error_code ec;
    const std::size_t n = socket_.receive_from(asio::buffer(datagram_), from, 0, ec);
    if (ec == asio::error::would_block || ec == asio::error::try_again) return;
    if (ec) {
      // ICMP port-unreachable from an earlier send surfaces here on Linux: not about this datagram.
      if (ec == asio::error::connection_refused) continue;
      refused(from, "receiving failed: " + ec.message());
      return;
    }
    try {
      const std::span<const std::uint8_t> bytes(datagram_.data(), n);
      if (n < wire::header_size) throw wire::ProtocolError("a datagram of " + std::to_string(n) + " bytes, shorter than a frame header");
      const wire::FrameHeader h = wire::decode_header(bytes.first<wire::header_size>(), static_cast<std::uint32_t>(datagram_.size()));
      if (h.type != wire::FrameType::message)
        throw wire::ProtocolError(std::string("a ") + wire::frame_type_name(h.type) + " frame, expected message");
      if (h.payload_size != n - wire::header_size)
        throw wire::ProtocolError("the header says " + std::to_string(h.payload_size) + " payload bytes, the datagram has " +
                                  std::to_string(n - wire::header_size));
      wire::decode_payload(bytes.subspan(wire::header_size), incoming_);
    } catch (const wire::ProtocolError& e) {
      refused(from, e.what());
      continue;
    }
    message(incoming_);
  }
}

}  // namespace ascari

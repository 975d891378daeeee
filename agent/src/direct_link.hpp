// A real agent's datagrams (docs/protocol.md, "Real agents"): its messages straight to the
// other real agents' ADDRESS and to the server for the simulated ones, its state reports to
// the server, and what arrives at its own address. One frame per UDP datagram; nothing here
// waits.
#pragma once

#include "frame_codec.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ascari {

using UdpEndpoint = boost::asio::ip::udp::endpoint;

// host:port to an endpoint; throws std::runtime_error naming `what` (e.g. "ADDRESS of agent 'r1'").
UdpEndpoint resolve_udp(const std::string& host_port, const std::string& what);

class DirectLink {
public:
  // Binds `local` (empty: any free port); throws std::runtime_error naming the address.
  explicit DirectLink(const std::string& local);
  std::uint16_t port() const;

  template <class Payload>
  void send(const UdpEndpoint& to, wire::FrameType type, const Payload& payload) {
    send_bytes(to, encoder_.encode(type, 0, 0, payload));
  }

  // Every message datagram that arrived since the last call, decoded, in arrival order. What
  // is not one (garbage, another type, a payload that does not decode) goes to `refused` with
  // the source and the reason.
  void receive(const std::function<void(wire::DirectMessage&)>& message,
               const std::function<void(const UdpEndpoint& from, const std::string& reason)>& refused);

private:
  void send_bytes(const UdpEndpoint& to, std::span<const std::uint8_t> bytes);

  boost::asio::io_context io_;
  boost::asio::ip::udp::socket socket_;
  wire::FrameEncoder encoder_;
  std::vector<std::uint8_t> datagram_;
  wire::DirectMessage incoming_;
};

}  // namespace ascari

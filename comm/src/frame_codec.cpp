#include "frame_codec.hpp"

namespace ascari::wire {

namespace {
void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(std::uint8_t* p, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<std::uint8_t>(v >> (8 * k));
}
void put64(std::uint8_t* p, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) p[k] = static_cast<std::uint8_t>(v >> (8 * k));
}
std::uint16_t get16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t get32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}
std::uint64_t get64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int k = 7; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}
}  // namespace

const ascari::detail::ByteSource*& detail::current_source() {
  thread_local const ascari::detail::ByteSource* source = nullptr;
  return source;
}

void detail::check_length(std::uint64_t count, std::size_t min_bytes_each) {
  const std::size_t left = current_source() ? current_source()->left() : 0;
  if (count > left / min_bytes_each)
    throw ProtocolError("payload does not decode: a length of " + std::to_string(count) + " does not fit in the " +
                        std::to_string(left) + " bytes left in the frame");
}

const char* frame_type_name(FrameType type) {
  switch (type) {
    case FrameType::hello: return "hello";
    case FrameType::welcome: return "welcome";
    case FrameType::refusal: return "refusal";
    case FrameType::step_state: return "step_state";
    case FrameType::step_commands: return "step_commands";
    case FrameType::agent_failure: return "agent_failure";
    case FrameType::shutdown: return "shutdown";
    case FrameType::state_report: return "state_report";
    case FrameType::message: return "message";
  }
  return "unknown";
}

// Layout: magic u32 | version u16 | type u16 | sender u32 | payload_size u32 | step u64
void encode_header(const FrameHeader& h, std::span<std::uint8_t, header_size> out) {
  put32(out.data(), magic);
  put16(out.data() + 4, h.version);
  put16(out.data() + 6, static_cast<std::uint16_t>(h.type));
  put32(out.data() + 8, h.sender);
  put32(out.data() + 12, h.payload_size);
  put64(out.data() + 16, h.step);
}

FrameHeader decode_header(std::span<const std::uint8_t, header_size> in, std::uint32_t max_payload) {
  if (get32(in.data()) != magic) throw ProtocolError("not the ASCARI protocol (bad magic bytes)");
  FrameHeader h;
  h.version = get16(in.data() + 4);
  if (h.version != protocol_version)
    throw ProtocolError("protocol version " + std::to_string(h.version) + ", this side speaks version " +
                        std::to_string(protocol_version));
  const std::uint16_t type = get16(in.data() + 6);
  if (type < static_cast<std::uint16_t>(FrameType::hello) || type > static_cast<std::uint16_t>(FrameType::message))
    throw ProtocolError("unknown frame type " + std::to_string(type));
  h.type = static_cast<FrameType>(type);
  h.sender = get32(in.data() + 8);
  h.payload_size = get32(in.data() + 12);
  if (h.payload_size > max_payload)
    throw ProtocolError("frame of " + std::to_string(h.payload_size) + " bytes is over the limit of " + std::to_string(max_payload));
  h.step = get64(in.data() + 16);
  return h;
}

FrameHeader decode_datagram(std::span<const std::uint8_t> datagram) {
  if (datagram.size() < header_size)
    throw ProtocolError("a datagram of " + std::to_string(datagram.size()) + " bytes, shorter than the " + std::to_string(header_size) +
                        "-byte frame header");
  if (datagram.size() > max_datagram_size)
    throw ProtocolError("a datagram of " + std::to_string(datagram.size()) + " bytes, over the limit of " + std::to_string(max_datagram_size));
  const FrameHeader h = decode_header(datagram.first<header_size>(), static_cast<std::uint32_t>(max_datagram_size - header_size));
  const std::size_t carried = datagram.size() - header_size;
  if (h.payload_size != carried)
    throw ProtocolError(std::string(h.payload_size > carried ? "truncated: " : "bytes after the frame: ") + "the header announces " +
                        std::to_string(h.payload_size) + " payload bytes, the datagram carries " + std::to_string(carried));
  return h;
}

void FrameEncoder::begin() { buffer_.resize(header_size); }

std::span<const std::uint8_t> FrameEncoder::finish(FrameType type, std::uint32_t sender, std::uint64_t step) {
  FrameHeader h;
  h.type = type;
  h.sender = sender;
  h.step = step;
  h.payload_size = static_cast<std::uint32_t>(buffer_.size() - header_size);
  encode_header(h, std::span<std::uint8_t, header_size>(buffer_.data(), header_size));
  return buffer_;
}

}  // namespace ascari::wire

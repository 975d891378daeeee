// Turns payloads into frames and frames into payloads, reusing one buffer per direction so
// that steady-state steps allocate nothing.
#pragma once

#include "wire_format.hpp"

#include <span>
#include <vector>

namespace ascari::wire {

class FrameEncoder {
public:
  // Header and payload, ready to write; valid until the next encode().
  template <class Payload>
  std::span<const std::uint8_t> encode(FrameType type, std::uint32_t sender, std::uint64_t step, const Payload& payload);

private:
  void begin();
  std::span<const std::uint8_t> finish(FrameType type, std::uint32_t sender, std::uint64_t step);
  template <class Payload> void write_payload(const Payload& payload);

  std::vector<std::uint8_t> buffer_;
};

// Checks a UDP datagram that must hold exactly one frame (real agents): long enough for a
// header, a header decode_header accepts, and a payload that is all the rest, no more, no
// less. Returns the header; throws ProtocolError naming the fault.
FrameHeader decode_datagram(std::span<const std::uint8_t> datagram);

// Decodes one payload; throws ProtocolError when the bytes are not a valid T or have bytes left.
template <class Payload>
void decode_payload(std::span<const std::uint8_t> bytes, Payload& out);

}  // namespace ascari::wire

#include "frame_codec_impl.hpp"

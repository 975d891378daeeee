// Incoming bytes cut into frames: read as much as the socket has into one buffer, then take
// every whole frame out of it. One recv per wake-up instead of one per header and payload.
#pragma once

#include "wire_format.hpp"

#include <optional>
#include <span>
#include <vector>

namespace ascari::wire {

struct Frame {
  FrameHeader header;
  std::span<const std::uint8_t> payload;  // valid until the next space() or compact()
};

class FrameBuffer {
public:
  explicit FrameBuffer(std::uint32_t max_payload) : max_payload_(max_payload) {}

  // Free room to read into, at least `at_least` bytes; then report what was read.
  std::span<std::uint8_t> space(std::size_t at_least = 65536);
  void filled(std::size_t bytes) { end_ += bytes; }

  // The next whole frame, if there is one; throws ProtocolError for a bad header (checked as
  // soon as its 24 bytes are in, before the payload is waited for).
  std::optional<Frame> next();
  // Drops the frames already taken, keeping a partial one.
  void compact();

private:
  std::uint32_t max_payload_;
  std::vector<std::uint8_t> bytes_;
  std::size_t begin_ = 0, end_ = 0;
};

}  // namespace ascari::wire

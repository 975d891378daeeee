#include "frame_buffer.hpp"

#include <algorithm>
#include <cstring>

namespace ascari::wire {

std::span<std::uint8_t> FrameBuffer::space(std::size_t at_least) {
  compact();
  if (bytes_.size() - end_ < at_least) bytes_.resize(end_ + at_least);
  return {bytes_.data() + end_, bytes_.size() - end_};
}

std::optional<Frame> FrameBuffer::next() {
  if (end_ - begin_ < header_size) return std::nullopt;
  const FrameHeader h = decode_header(std::span<const std::uint8_t, header_size>(bytes_.data() + begin_, header_size), max_payload_);
  if (end_ - begin_ < header_size + h.payload_size) return std::nullopt;
  const Frame frame{h, {bytes_.data() + begin_ + header_size, h.payload_size}};
  begin_ += header_size + h.payload_size;
  return frame;
}

void FrameBuffer::compact() {
  if (begin_ == 0) return;
  std::memmove(bytes_.data(), bytes_.data() + begin_, end_ - begin_);
  end_ -= begin_;
  begin_ = 0;
}

}  // namespace ascari::wire

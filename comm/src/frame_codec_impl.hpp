// Template definitions of frame_codec.hpp: cereal over an in-memory stream buffer.
#pragma once

#include <cereal/archives/portable_binary.hpp>

#include <istream>
#include <ostream>

namespace ascari::wire {

template <class Payload>
void FrameEncoder::write_payload(const Payload& payload) {
  ascari::detail::ByteSink sink(buffer_);
  std::ostream stream(&sink);
  cereal::PortableBinaryOutputArchive archive(stream);
  archive(payload);
}

template <class Payload>
std::span<const std::uint8_t> FrameEncoder::encode(FrameType type, std::uint32_t sender, std::uint64_t step,
                                                   const Payload& payload) {
  begin();
  write_payload(payload);
  return finish(type, sender, step);
}

template <class Payload>
void decode_payload(std::span<const std::uint8_t> bytes, Payload& out) {
  ascari::detail::ByteSource source(bytes);
  std::istream stream(&source);
  struct CurrentSource {
    explicit CurrentSource(const ascari::detail::ByteSource* s) { detail::current_source() = s; }
    ~CurrentSource() { detail::current_source() = nullptr; }
  } current(&source);
  try {
    cereal::PortableBinaryInputArchive archive(stream);
    archive(out);
  } catch (const cereal::Exception& e) {
    throw ProtocolError(std::string("payload does not decode: ") + e.what());
  }
  if (source.left() != 0) throw ProtocolError("payload has " + std::to_string(source.left()) + " bytes left over");
}

}  // namespace ascari::wire

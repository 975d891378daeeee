// Template definitions of frame_codec.hpp: cereal over an in-memory stream buffer.
#pragma once

#include <cereal/archives/portable_binary.hpp>

#include <istream>
#include <ostream>
#include <streambuf>

namespace ascari::wire {

namespace detail {

// Appends to a byte vector, so the vector's capacity is reused frame after frame.
class VectorSink : public std::streambuf {
public:
  explicit VectorSink(std::vector<std::uint8_t>& out) : out_(out) {}

protected:
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    out_.insert(out_.end(), reinterpret_cast<const std::uint8_t*>(s), reinterpret_cast<const std::uint8_t*>(s) + n);
    return n;
  }
  int_type overflow(int_type c) override {
    if (c != traits_type::eof()) out_.push_back(static_cast<std::uint8_t>(c));
    return c;
  }

private:
  std::vector<std::uint8_t>& out_;
};

}  // namespace detail

template <class Payload>
void FrameEncoder::write_payload(const Payload& payload) {
  detail::VectorSink sink(buffer_);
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
  detail::SpanSource source(bytes);
  std::istream stream(&source);
  struct CurrentSource {
    explicit CurrentSource(const detail::SpanSource* s) { detail::current_source() = s; }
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

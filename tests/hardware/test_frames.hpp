// Frames built by hand from the protocol header's parts, for tests that send what no correct
// host would.
#pragma once

#include "ascari_serial_protocol.h"

#include <cstdint>
#include <vector>

namespace ascari::test {

using Bytes = std::vector<std::uint8_t>;

// One frame before COBS; the length byte says payload.size().
inline Bytes raw_frame(std::uint8_t type, std::uint8_t seq, const Bytes& payload) {
  Bytes raw(serial::max_frame);
  raw.resize(serial::write_frame(type, seq, payload.data(), static_cast<std::uint8_t>(payload.size()), raw.data()));
  return raw;
}

// A raw frame whose header was edited, with its CRC made right again.
inline Bytes resealed(Bytes raw) {
  const auto body = static_cast<std::uint8_t>(raw.size() - serial::crc_size);
  serial::put_u16(raw.data() + body, serial::crc16(raw.data(), body));
  return raw;
}

// A raw frame as it goes on the wire: delimiters and COBS.
inline Bytes wrapped(const Bytes& raw) {
  Bytes out(serial::max_encoded);
  out.resize(serial::wrap_frame(raw.data(), static_cast<std::uint8_t>(raw.size()), out.data()));
  return out;
}

template <class Payload>
Bytes on_wire(const Payload& payload, std::uint8_t seq = 0) {
  Bytes out(serial::max_encoded);
  out.resize(serial::encode(payload, seq, out.data()));
  return out;
}

inline Bytes operator+(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace ascari::test

// libFuzzer target: any bytes fed to the frame decoder either decode or raise ProtocolError —
// never a crash, a hang, a sanitizer report or an unbounded allocation.
#include "frame_codec.hpp"

#include <cstddef>
#include <cstdint>

using namespace ascari::wire;

template <class Payload>
static void try_decode(std::span<const std::uint8_t> bytes) {
  Payload p;
  try {
    decode_payload(bytes, p);
  } catch (const ProtocolError&) {
  }
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < header_size) return 0;
  FrameHeader h;
  try {
    h = decode_header(std::span<const std::uint8_t, header_size>(data, header_size), 1u << 20);
  } catch (const ProtocolError&) {
    return 0;
  }
  const std::span<const std::uint8_t> payload(data + header_size, size - header_size);
  switch (h.type) {
    case FrameType::hello: try_decode<Hello>(payload); break;
    case FrameType::welcome: try_decode<Welcome>(payload); break;
    case FrameType::refusal: try_decode<Refusal>(payload); break;
    case FrameType::step_state: try_decode<StepState>(payload); break;
    case FrameType::step_commands: try_decode<StepCommands>(payload); break;
    case FrameType::agent_failure: try_decode<AgentFailure>(payload); break;
    case FrameType::shutdown: try_decode<Shutdown>(payload); break;
  }
  return 0;
}

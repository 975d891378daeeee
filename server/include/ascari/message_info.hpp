// What a channel stage learns of a message passing through its chain.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace ascari {

using AgentId = std::uint32_t;

// One message passing through the chain.
struct MessageInfo {
  std::uint64_t id = 0;  // unique within the run, in sending order
  AgentId sender = 0;
  bool broadcast = true;
  std::string_view topic;
  std::string_view type_name;
  std::span<const std::uint8_t> bytes;  // the serialized message
  double sent_at = 0;
  std::uint64_t sent_step = 0;
  // The sender's own count of the messages it sent before this one (0 for its first), on
  // every topic: unlike `id`, it does not depend on what other agents send.
  std::uint64_t sequence = 0;
};

}  // namespace ascari

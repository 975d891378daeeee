// Reproducible random draws for channel stages, one stream per link.
#pragma once

#include <ascari/message_info.hpp>

#include <array>
#include <cstddef>
#include <cstdint>

namespace ascari {

// Reproducible draws per message and link: the draws of a message on link (sender, receiver)
// depend only on the stage's seed, the link and the sender's number for the message
// (MessageInfo::sequence), never on other agents' traffic, on what the stages before this one
// let through, on the thread count or on the process layout. A message has as many draws on a
// link as a stage asks for (the k-th is uniform(message, receiver, k)); asking again gives the
// same numbers. Nothing is kept between draws, so any thread may draw at any time.
class LinkRandom {
public:
  explicit LinkRandom(std::uint64_t seed = 0) : seed_(seed) {}
  // The message's k-th draw on the link, uniform in [0, 1).
  double uniform(const MessageInfo& message, AgentId receiver, std::uint32_t k = 0) const {
    return unit(key(message, receiver), k);
  }
  // The same draw, uniform in [a, b).
  double uniform_in(const MessageInfo& message, AgentId receiver, double a, double b, std::uint32_t k = 0) const {
    return a + (b - a) * uniform(message, receiver, k);
  }
  // The message's first N draws on the link (the same numbers as uniform() for k = 0 ... N - 1).
  template <std::size_t N>
  std::array<double, N> uniforms(const MessageInfo& message, AgentId receiver) const {
    const std::uint64_t at = key(message, receiver);
    std::array<double, N> out;
    for (std::size_t k = 0; k < N; ++k) out[k] = unit(at, static_cast<std::uint32_t>(k));
    return out;
  }

private:
  static constexpr std::uint64_t golden = 0x9e3779b97f4a7c15ull;

  std::uint64_t key(const MessageInfo& message, AgentId receiver) const {
    const std::uint64_t link = (static_cast<std::uint64_t>(message.sender) << 32) | receiver;
    return mix(seed_ ^ mix(link + golden) ^ (message.sequence * 0xd1b54a32d192ed03ull));
  }
  // SplitMix64's k-th output from the state `key`, as a multiple of 2^-53.
  static double unit(std::uint64_t key, std::uint32_t k) {
    return static_cast<double>(mix(key + (std::uint64_t{k} + 1) * golden) >> 11) * 0x1.0p-53;
  }
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }

  std::uint64_t seed_;
};

}  // namespace ascari

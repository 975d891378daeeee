// Reproducible random draws for channel stages, one stream per link.
#pragma once

#include <cstdint>
#include <unordered_map>

namespace ascari {

using AgentId = std::uint32_t;

// Reproducible draws per link: the n-th draw on link (sender, receiver) depends only on the
// stage's seed, the link and n, never on other links' traffic, the thread count or the
// process layout. Eight bytes of state per link that was ever used.
class LinkRandom {
public:
  explicit LinkRandom(std::uint64_t seed = 0) : seed_(seed) {}
  // Uniform in [0, 1).
  double uniform(AgentId sender, AgentId receiver) {
    const std::uint64_t link = (static_cast<std::uint64_t>(sender) << 32) | receiver;
    const std::uint64_t n = draws_[link]++;
    return static_cast<double>(mix(seed_ ^ mix(link + 0x9e3779b97f4a7c15ull) ^ (n * 0xd1b54a32d192ed03ull)) >> 11) * 0x1.0p-53;
  }
  double uniform(AgentId sender, AgentId receiver, double a, double b) { return a + (b - a) * uniform(sender, receiver); }

private:
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  std::uint64_t seed_;
  std::unordered_map<std::uint64_t, std::uint64_t> draws_;
};

}  // namespace ascari

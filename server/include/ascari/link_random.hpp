// Reproducible random draws for channel stages, one stream per link.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ascari {

using AgentId = std::uint32_t;

// Reproducible draws per link: the n-th draw on link (sender, receiver) depends only on the
// stage's seed, the link and n, never on other links' traffic, the thread count or the
// process layout. Sixteen bytes of state per link that was ever used, kept per sender in a
// row sorted by receiver: a broadcast's receivers come in ascending order, so its look-ups
// walk one short row instead of visiting a node per link scattered over a hash map. Rows are
// indexed by sender id (agent ids are the world's indices, dense from 0). Draws for different
// senders may run on different threads at once when their rows were made beforehand: those of
// senders below `agents` (ChannelSetup::agents) are made by the constructor.
class LinkRandom {
public:
  explicit LinkRandom(std::uint64_t seed = 0, std::size_t agents = 0) : seed_(seed), rows_(agents) {}
  // Uniform in [0, 1).
  double uniform(AgentId sender, AgentId receiver) { return uniforms<1>(sender, receiver)[0]; }
  double uniform(AgentId sender, AgentId receiver, double a, double b) { return a + (b - a) * uniform(sender, receiver); }
  // The next N draws of the link at once (the same numbers as N calls of uniform()), with one
  // look-up of the link.
  template <std::size_t N>
  std::array<double, N> uniforms(AgentId sender, AgentId receiver) {
    Link& l = find(sender, receiver);
    const std::uint64_t n = l.draws;
    l.draws += N;
    const std::uint64_t link = mix(((static_cast<std::uint64_t>(sender) << 32) | receiver) + 0x9e3779b97f4a7c15ull);
    std::array<double, N> out;
    for (std::size_t k = 0; k < N; ++k)
      out[k] = static_cast<double>(mix(seed_ ^ link ^ ((n + k) * 0xd1b54a32d192ed03ull)) >> 11) * 0x1.0p-53;
    return out;
  }

private:
  struct Link {
    AgentId receiver;
    std::uint64_t draws;  // how many the link has had
  };

  // Per sender, sorted by receiver, with where its last link found is: its own, so that
  // senders' look-ups touch only their own rows.
  struct Row {
    std::vector<Link> links;
    std::size_t last = 0;
  };

  // The link's entry. Looked for first where the sender's last link found was: the same link
  // drawn again, or a broadcast's next receiver, usually the next entry of the row.
  Link& find(AgentId sender, AgentId receiver) {
    if (sender < rows_.size()) {
      Row& row = rows_[sender];
      if (row.last < row.links.size()) {
        if (row.links[row.last].receiver == receiver) return row.links[row.last];
        if (row.last + 1 < row.links.size() && row.links[row.last + 1].receiver == receiver) return row.links[++row.last];
      }
    }
    return search(sender, receiver);
  }
  // The link's entry anywhere in its row, made on its first draw.
  Link& search(AgentId sender, AgentId receiver) {
    if (sender >= rows_.size()) rows_.resize(static_cast<std::size_t>(sender) + 1);
    Row& row = rows_[sender];
    const std::size_t from = row.last < row.links.size() && row.links[row.last].receiver < receiver ? row.last : 0;
    auto at = std::lower_bound(row.links.begin() + static_cast<std::ptrdiff_t>(from), row.links.end(), receiver,
                               [](const Link& l, AgentId r) { return l.receiver < r; });
    if (at == row.links.end() || at->receiver != receiver) at = row.links.insert(at, Link{receiver, 0});
    row.last = static_cast<std::size_t>(at - row.links.begin());
    return *at;
  }

  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }

  std::uint64_t seed_;
  std::vector<Row> rows_;  // by sender id
};

}  // namespace ascari

// What a control law in an agent process publishes — its drawings and its metrics — crosses to
// the server inside its step commands, as changes only: a layer that changed goes whole, a
// metric value that changed goes again, series samples go once. The server keeps a copy per
// agent, which observers draw and the run's statistics report as if the law ran in the server.
#pragma once

#include "wire_format.hpp"

#include <ascari/publisher.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace ascari {

// Agent side: what changed since the last collect().
class PublicationTracker {
public:
  void collect(const Publisher& law, wire::Publication& out);

private:
  std::vector<std::uint64_t> layer_revisions_;  // as sent, by layer index
  std::vector<double> values_sent_;             // by value index
  std::vector<std::size_t> samples_sent_;       // by series index
};

// Server side, into its copy of the law's publisher. Throws wire::ProtocolError for a
// malformed shape or metric name.
void apply(const wire::Publication& publication, Publisher& copy);

// Why a shape cannot be drawn (a kind out of range, points that do not fit its kind, a
// non-finite size), or empty when it can.
std::string shape_fault(const Shape& shape);

}  // namespace ascari

// The topological map of traffic control: named nodes with positions, and undirected arcs
// between them, each a lane for one robot at a time. Read from the world variable MAP by the
// traffic_control law (each robot) and by the traffic_map world plugin (the server):
//
//   MAP:
//     radius: 0.5                        # m: a robot within this of a node is on the node
//     nodes: {n0: [0, 0], n1: [4, 0], n2: [4, 4]}
//     arcs: [[n0, n1], [n1, n2]]
//
// Every node and every arc is a resource: nodes are resources 0 .. N-1 in the order of
// `nodes`, arcs N .. N+A-1 in the order of `arcs`, the same for every agent that reads the
// same MAP. The map is checked so that where a robot is says which resource it occupies:
// node discs do not overlap, no arc passes over a third node's disc, and arcs do not cross.
#pragma once

#include <ascari/value.hpp>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace ascari::traffic {

// A node or an arc, numbered as above (the same type as the law's resource_locks.hpp).
using Resource = std::uint32_t;

struct MapNode {
  std::string name;
  double x = 0, y = 0;
};

struct MapArc {
  std::size_t a = 0, b = 0;  // node indices
  double length = 0;
};

class TrafficMap {
public:
  // Throws ParameterError at the place in the config of what is wrong.
  static TrafficMap from(const Value& map);

  const std::vector<MapNode>& nodes() const { return nodes_; }
  const std::vector<MapArc>& arcs() const { return arcs_; }
  double radius() const { return radius_; }
  std::size_t resource_count() const { return nodes_.size() + arcs_.size(); }

  Resource node_resource(std::size_t node) const { return static_cast<Resource>(node); }
  Resource arc_resource(std::size_t arc) const { return static_cast<Resource>(nodes_.size() + arc); }
  // "node 'n3'" or "arc n3-n4", for messages.
  std::string describe(Resource r) const;

  // A node by name, or by its index in `nodes` when `ref` is a whole number that is no
  // node's name (so that COUNT-replicated agents can say `start: 'i'`); fails at `ref`.
  std::size_t node(const Value& ref, const std::string& what) const;
  std::optional<std::size_t> arc_between(std::size_t a, std::size_t b) const;

  struct Link {
    std::size_t node, arc;
  };
  const std::vector<Link>& links(std::size_t node) const { return links_[node]; }
  bool connected(std::size_t a, std::size_t b) const { return component_[a] == component_[b]; }

  // The cheapest node sequence from `from` to `to` (both included), an arc costing its length
  // plus the penalty of the arc and of the node it enters (`penalty` indexed by resource, or
  // empty for none); empty when `to` cannot be reached.
  std::vector<std::size_t> shortest_path(std::size_t from, std::size_t to, std::span<const double> penalty) const;

private:
  std::vector<MapNode> nodes_;
  std::vector<MapArc> arcs_;
  std::vector<std::vector<Link>> links_;
  std::vector<std::size_t> component_;
  double radius_ = 0.5;
};

}  // namespace ascari::traffic

#include "traffic/traffic_map.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

namespace ascari::traffic {

namespace {

std::string node_names(const std::vector<MapNode>& nodes) {
  constexpr std::size_t shown = 12;
  std::string out;
  for (std::size_t k = 0; k < nodes.size() && k < shown; ++k) out += (k ? ", " : "") + nodes[k].name;
  if (nodes.size() > shown) out += ", ... (" + std::to_string(nodes.size()) + " in all)";
  return out;
}

double distance(const MapNode& a, const MapNode& b) { return std::hypot(a.x - b.x, a.y - b.y); }

double distance_to_segment(const MapNode& p, const MapNode& a, const MapNode& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double along = std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
  return std::hypot(p.x - (a.x + along * dx), p.y - (a.y + along * dy));
}

// Twice the signed area of the triangle (a, b, c): its sign says on which side of ab c is.
double turn(const MapNode& a, const MapNode& b, const MapNode& c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

}  // namespace

TrafficMap TrafficMap::from(const Value& map) {
  TrafficMap out;
  for (const Value::Entry& e : map.as_map())
    if (e.key != "nodes" && e.key != "arcs" && e.key != "radius")
      e.value.fail("MAP: unknown key '" + e.key + "' (expected nodes, arcs and radius)");
  if (const Value* radius = map.find("radius")) {
    out.radius_ = radius->as_number();
    if (!(out.radius_ > 0)) radius->fail("MAP radius: expected a positive number of metres, got " + radius->as_string());
  }

  const Value& nodes = map.at("nodes");
  if (!nodes.is_map() || nodes.as_map().empty())
    nodes.fail("MAP nodes: expected a map of names to positions, like {n0: [0, 0], n1: [4, 0]}");
  for (const Value::Entry& e : nodes.as_map()) {
    const auto position = e.value.as<std::array<double, 2>>();
    const MapNode node{e.key, position[0], position[1]};
    for (const MapNode& other : out.nodes_)
      if (distance(node, other) < 2 * out.radius_)
        e.value.fail("MAP nodes: '" + node.name + "' is " + Value::format_number(distance(node, other)) + " m from '" + other.name +
                     "': nodes must be at least 2 * radius (" + Value::format_number(2 * out.radius_) +
                     " m) apart, so that a robot is on one node at most");
    out.nodes_.push_back(node);
  }
  out.links_.resize(out.nodes_.size());

  const Value& arcs = map.at("arcs");
  for (const Value& item : arcs.as_list()) {
    if (!item.is_list() || item.as_list().size() != 2) item.fail("MAP arcs: expected a pair of nodes [a, b]");
    const std::size_t a = out.node(item.as_list()[0], "MAP arcs"), b = out.node(item.as_list()[1], "MAP arcs");
    const std::string name = out.nodes_[a].name + "-" + out.nodes_[b].name;
    if (a == b) item.fail("MAP arcs: arc " + name + " joins a node to itself");
    if (out.arc_between(a, b)) item.fail("MAP arcs: arc " + name + " is listed twice");
    for (std::size_t c = 0; c < out.nodes_.size(); ++c)
      if (c != a && c != b && distance_to_segment(out.nodes_[c], out.nodes_[a], out.nodes_[b]) < out.radius_)
        item.fail("MAP arcs: arc " + name + " passes over node '" + out.nodes_[c].name + "': split it into " + out.nodes_[a].name + "-" +
                  out.nodes_[c].name + " and " + out.nodes_[c].name + "-" + out.nodes_[b].name);
    for (const MapArc& other : out.arcs_) {
      const MapNode &p = out.nodes_[a], &q = out.nodes_[b], &r = out.nodes_[other.a], &s = out.nodes_[other.b];
      if (turn(p, q, r) * turn(p, q, s) < 0 && turn(r, s, p) * turn(r, s, q) < 0)
        item.fail("MAP arcs: arc " + name + " crosses arc " + r.name + "-" + s.name +
                  ": robots on both would meet where they cross; put a node there");
    }
    out.links_[a].push_back({b, out.arcs_.size()});
    out.links_[b].push_back({a, out.arcs_.size()});
    out.arcs_.push_back({a, b, distance(out.nodes_[a], out.nodes_[b])});
  }

  // Connected components, for a clear error on a goal that cannot be reached.
  constexpr std::size_t unseen = std::numeric_limits<std::size_t>::max();
  out.component_.assign(out.nodes_.size(), unseen);
  for (std::size_t root = 0; root < out.nodes_.size(); ++root) {
    if (out.component_[root] != unseen) continue;
    std::vector<std::size_t> stack{root};
    out.component_[root] = root;
    while (!stack.empty()) {
      const std::size_t n = stack.back();
      stack.pop_back();
      for (const Link& l : out.links_[n])
        if (out.component_[l.node] == unseen) {
          out.component_[l.node] = root;
          stack.push_back(l.node);
        }
    }
  }
  return out;
}

std::string TrafficMap::describe(Resource r) const {
  if (r < nodes_.size()) return "node '" + nodes_[r].name + "'";
  const MapArc& arc = arcs_[r - nodes_.size()];
  return "arc " + nodes_[arc.a].name + "-" + nodes_[arc.b].name;
}

std::size_t TrafficMap::node(const Value& ref, const std::string& what) const {
  const std::string& text = ref.as_string();
  for (std::size_t k = 0; k < nodes_.size(); ++k)
    if (nodes_[k].name == text) return k;
  if (ref.is_number()) {
    const double index = ref.as_number();
    if (index >= 0 && index < static_cast<double>(nodes_.size()) && index == std::floor(index)) return static_cast<std::size_t>(index);
    ref.fail(what + ": node index " + Value::format_number(index) + " is not between 0 and " + std::to_string(nodes_.size() - 1));
  }
  ref.fail(what + ": unknown node '" + text + "' (MAP nodes: " + node_names(nodes_) + ")");
}

std::optional<std::size_t> TrafficMap::arc_between(std::size_t a, std::size_t b) const {
  for (const Link& l : links_[a])
    if (l.node == b) return l.arc;
  return std::nullopt;
}

std::vector<std::size_t> TrafficMap::shortest_path(std::size_t from, std::size_t to, std::span<const double> penalty) const {
  constexpr double infinity = std::numeric_limits<double>::infinity();
  const auto extra = [&](Resource r) { return penalty.empty() ? 0.0 : penalty[r]; };
  std::vector<double> cost(nodes_.size(), infinity);
  std::vector<std::size_t> previous(nodes_.size(), from);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  cost[from] = 0;
  open.push({0, from});
  while (!open.empty()) {
    const auto [c, n] = open.top();
    open.pop();
    if (c > cost[n]) continue;
    if (n == to) break;
    for (const Link& l : links_[n]) {
      const double through = c + arcs_[l.arc].length + extra(arc_resource(l.arc)) + extra(node_resource(l.node));
      if (through < cost[l.node]) {
        cost[l.node] = through;
        previous[l.node] = n;
        open.push({through, l.node});
      }
    }
  }
  if (cost[to] == infinity) return {};
  std::vector<std::size_t> path{to};
  while (path.back() != from) path.push_back(previous[path.back()]);
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace ascari::traffic

#include "scene.hpp"

#include <algorithm>
#include <cmath>

namespace ascari::viewer {

namespace {
int index_of(const std::vector<std::string>& names, const char* name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

// The `area` of the chain's range stage, "" without one: links are drawn only when a range
// stage decides who hears whom (without one, everyone hears everyone).
std::string range_rule(const observer::World& world) {
  for (const observer::Stage& s : world.channel) {
    if (s.plugin != "range") continue;
    for (const observer::Setting& p : s.parameters)
      if (p.key == "area") return p.text;
    return "sender";
  }
  return {};
}

bool hears(const std::string& rule, double d, double r_sender, double r_receiver) {
  if (rule == "receiver") return d <= r_receiver;
  if (rule == "both") return d <= std::min(r_sender, r_receiver);
  if (rule == "either") return d <= std::max(r_sender, r_receiver);
  return d <= r_sender;
}
}  // namespace

void Scene::set_world(observer::World world) {
  world.validate();
  world_ = std::move(world);
  state_at_ = world_.state_offsets();
  command_at_ = world_.command_offsets();
  axes_.clear();
  for (const observer::Behavior& b : world_.behaviors)
    axes_.push_back({index_of(b.states, "x"), index_of(b.states, "y"), index_of(b.states, "theta")});
  link_rule_ = range_rule(world_);
  snapshot_ = {};
  has_state_ = false;
  step_ = 0;
  trails_.assign(world_.agents.size(), {});
  flashes_.clear();
  drawings_ = {};
  drawing_layers_.clear();
  seen_.reset();
}

void Scene::update(const observer::Snapshot& snapshot, std::uint64_t step, double now) {
  snapshot.validate(world_);
  snapshot_ = snapshot;
  step_ = step;
  has_state_ = true;
  for (std::size_t i = 0; i < world_.agents.size(); ++i) {
    const std::optional<Pose> p = pose(i);
    if (!p) continue;
    if (!seen_) seen_ = Extent{p->x, p->y, p->x, p->y};
    seen_ = Extent{std::min(seen_->xmin, p->x), std::min(seen_->ymin, p->y), std::max(seen_->xmax, p->x), std::max(seen_->ymax, p->y)};
    Trail& t = trails_[i];
    if (!t.points.empty() && t.points.back() == Point{p->x, p->y}) continue;
    t.points.push_back({p->x, p->y});
    t.times.push_back(snapshot.time);
    while (!t.times.empty() && t.times.front() < snapshot.time - trail_seconds) {
      t.times.pop_front();
      t.points.pop_front();
    }
  }
  for (const observer::Event& e : snapshot.events)
    if (e.kind != observer::Event::Kind::sent) flashes_.push_back({e.kind, e.sender, e.receiver, now});
  while (flashes_.size() > max_flashes) flashes_.pop_front();
  expire_flashes(now);
}

void Scene::set_drawings(observer::DrawingSet drawings) {
  drawings.validate(world_);
  drawings_ = std::move(drawings);
  for (const observer::Layer& l : drawings_.layers)
    if (std::find(drawing_layers_.begin(), drawing_layers_.end(), l.name) == drawing_layers_.end()) drawing_layers_.push_back(l.name);
}

void Scene::clear_trails() {
  for (Trail& t : trails_) t = {};
}

void Scene::expire_flashes(double now) {
  while (!flashes_.empty() && flashes_.front().born < now - flash_seconds) flashes_.pop_front();
}

std::span<const double> Scene::state(std::size_t i) const {
  if (!has_state_) return {};
  return std::span<const double>(snapshot_.states).subspan(state_at_[i], state_at_[i + 1] - state_at_[i]);
}

std::span<const double> Scene::command(std::size_t i) const {
  if (!has_state_) return {};
  return std::span<const double>(snapshot_.commands).subspan(command_at_[i], command_at_[i + 1] - command_at_[i]);
}

std::optional<Pose> Scene::pose(std::size_t i) const {
  const Axes& a = axes_[world_.agents[i].behavior];
  const std::span<const double> x = state(i);
  if (a.x < 0 || a.y < 0 || x.empty()) return std::nullopt;
  Pose p{x[static_cast<std::size_t>(a.x)], x[static_cast<std::size_t>(a.y)], std::nullopt};
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::nullopt;
  if (a.theta >= 0 && std::isfinite(x[static_cast<std::size_t>(a.theta)])) p.theta = x[static_cast<std::size_t>(a.theta)];
  return p;
}

std::vector<Link> Scene::links() const {
  std::vector<Link> out;
  if (!has_state_) return out;
  if (snapshot_.hearing_known) {
    for (const observer::Hearing& h : snapshot_.hearing) {
      if (!pose(h.sender)) continue;
      for (const std::uint32_t r : h.receivers)
        if (r != h.sender && pose(r)) out.push_back(r < h.sender ? Link{r, h.sender, true, false} : Link{h.sender, r, false, true});
    }
    std::sort(out.begin(), out.end(), [](const Link& l, const Link& m) { return l.a < m.a || (l.a == m.a && l.b < m.b); });
    // Both directions of a pair are two entries next to each other: merge them.
    std::size_t kept = 0;
    for (std::size_t k = 0; k < out.size(); ++k) {
      if (kept > 0 && out[kept - 1].a == out[k].a && out[kept - 1].b == out[k].b) {
        out[kept - 1].a_hears_b |= out[k].a_hears_b;
        out[kept - 1].b_hears_a |= out[k].b_hears_a;
      } else {
        out[kept++] = out[k];
      }
    }
    out.resize(kept);
    return out;
  }
  if (link_rule_.empty()) return out;
  // A sweep along x: only agents closer in x than the largest radius can hear each other.
  struct Placed {
    std::uint32_t id;
    double x, y, r;
  };
  std::vector<Placed> placed;
  double reach = 0;
  for (std::size_t i = 0; i < world_.agents.size(); ++i)
    if (const std::optional<Pose> p = pose(i)) {
      placed.push_back({static_cast<std::uint32_t>(i), p->x, p->y, world_.agents[i].radius});
      reach = std::max(reach, world_.agents[i].radius);
    }
  std::sort(placed.begin(), placed.end(), [](const Placed& a, const Placed& b) { return a.x < b.x || (a.x == b.x && a.id < b.id); });
  for (std::size_t k = 0; k < placed.size(); ++k)
    for (std::size_t m = k + 1; m < placed.size() && placed[m].x - placed[k].x <= reach; ++m) {
      const Placed &a = placed[k], &b = placed[m];
      const double d = std::hypot(a.x - b.x, a.y - b.y);
      const bool a_hears_b = hears(link_rule_, d, b.r, a.r), b_hears_a = hears(link_rule_, d, a.r, b.r);
      if (!a_hears_b && !b_hears_a) continue;
      out.push_back(a.id < b.id ? Link{a.id, b.id, a_hears_b, b_hears_a} : Link{b.id, a.id, b_hears_a, a_hears_b});
    }
  std::sort(out.begin(), out.end(), [](const Link& l, const Link& m) { return l.a < m.a || (l.a == m.a && l.b < m.b); });
  return out;
}

std::optional<Extent> Scene::extent() const {
  if (world_.bounds.size() == 4) return Extent{world_.bounds[0], world_.bounds[1], world_.bounds[2], world_.bounds[3]};
  return seen_;
}

std::optional<std::size_t> Scene::agent_at(double x, double y, double radius) const {
  std::optional<std::size_t> best;
  double best_d = radius;
  for (std::size_t i = 0; i < world_.agents.size(); ++i)
    if (const std::optional<Pose> p = pose(i)) {
      const double d = std::hypot(p->x - x, p->y - y);
      if (d <= best_d) {
        best = i;
        best_d = d;
      }
    }
  return best;
}

}  // namespace ascari::viewer

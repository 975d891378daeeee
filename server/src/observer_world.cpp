#include "observer_world.hpp"

#include <array>
#include <charconv>

namespace ascari {

std::string value_text(const Value& v) {
  if (v.is_null()) return "~";
  std::string out;
  if (v.is_list()) {
    for (const Value& item : v.as_list()) out += (out.empty() ? "" : ", ") + value_text(item);
    return "[" + out + "]";
  }
  if (v.is_map()) {
    for (const Value::Entry& e : v.as_map()) out += (out.empty() ? "" : ", ") + e.key + ": " + value_text(e.value);
    return "{" + out + "}";
  }
  const std::string& text = v.as_string();
  if (!v.is_number()) return text;
  char shortest[32];
  const std::string number(shortest, std::to_chars(shortest, shortest + sizeof shortest, v.as_number()).ptr);
  return text == number ? text : text + " = " + number;
}

namespace {
std::vector<observer::Setting> settings(const Parameters& p) {
  std::vector<observer::Setting> out;
  if (p.value().is_map())
    for (const Value::Entry& e : p.value().as_map()) out.push_back({e.key, value_text(e.value)});
  return out;
}

std::vector<double> bounds(const WorldConfig& world) {
  const Value* v = world.world.find("BOUNDS");
  if (!v) return {};
  const std::string expected = (v->where().empty() ? "" : v->where() + ": ") +
                               "BOUNDS: expected [xmin, ymin, xmax, ymax] with xmin < xmax and ymin < ymax";
  std::array<double, 4> b{};
  try {
    b = v->as<std::array<double, 4>>();
  } catch (const ParameterError&) {
    throw ConfigError(expected + ", got " + value_text(*v));
  }
  if (!(b[0] < b[2] && b[1] < b[3])) throw ConfigError(expected + ", got " + value_text(*v));
  return {b.begin(), b.end()};
}
}  // namespace

observer::World describe_world(const WorldConfig& world, const std::vector<bool>& remote) {
  observer::World w;
  w.config = world.file;
  w.time_step = world.time_step;
  w.control_period = world.control_period();
  w.duration = world.duration.value_or(0);
  w.bounds = bounds(world);
  for (const BehaviorConfig& b : world.behaviors) w.behaviors.push_back({b.name, b.states, b.commands});
  for (std::size_t i = 0; i < world.agents.size(); ++i) {
    const AgentConfig& a = world.agents[i];
    w.agents.push_back({a.name, static_cast<std::uint32_t>(a.behavior), a.area.radius, a.controller,
                        i < remote.size() && remote[i], settings(a.parameters)});
  }
  for (const ChannelStageConfig& s : world.linked_chain()) w.channel.push_back({s.plugin, settings(s.parameters)});
  for (const ChannelStageConfig& s : world.world_plugins) w.world_plugins.push_back({s.plugin, settings(s.parameters)});
  for (const Obstacle& o : world.obstacles) w.obstacles.push_back({o.points, o.closed});
  return w;
}

}  // namespace ascari

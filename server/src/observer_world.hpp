// The world as observers see it (the observer protocol's world frame): behaviours, agents
// with their communication radius and parameters as text, the channel chain, and the BOUNDS
// world variable. Built from a loaded config by the server, and by the viewer for a replay.
#pragma once

#include "observer_format.hpp"
#include "world.hpp"

#include <string>
#include <vector>

namespace ascari {

// remote[i]: agent i's control law runs in an agent process. Throws ConfigError when the
// BOUNDS world variable is not [xmin, ymin, xmax, ymax] with xmin < xmax and ymin < ymax.
observer::World describe_world(const WorldConfig& world, const std::vector<bool>& remote);

// A parameter as the config wrote it: `0.5`, `R*cos(2*pi*i/N) = 20`, `[1, 2]`, `{a: 1}`.
std::string value_text(const Value& value);

}  // namespace ascari

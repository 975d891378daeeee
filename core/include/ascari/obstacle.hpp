// A static obstacle of the world (the config's OBSTACLES), in world coordinates: a closed
// polygon, or an open chain of wall segments. Control laws read them as a map
// (AgentSetup::obstacles()); channels see their edges as walls (AgentStates::walls).
#pragma once

#include <ascari/drawing.hpp>

#include <vector>

namespace ascari {

struct Obstacle {
  std::vector<Point> points;
  bool closed = false;  // a polygon: the last point joins the first
};

}  // namespace ascari

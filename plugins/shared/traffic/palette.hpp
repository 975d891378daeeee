// The colour of each robot in traffic drawings, by its index among the agents: the law draws
// its claims and the traffic_map world plugin its occupancy in the same colour.
#pragma once

#include <ascari/drawing.hpp>

#include <array>
#include <cstddef>

namespace ascari::traffic {

inline constexpr std::array<Color, 10> palette = {{{31, 119, 180, 255},
                                                   {255, 127, 14, 255},
                                                   {44, 160, 44, 255},
                                                   {214, 39, 40, 255},
                                                   {148, 103, 189, 255},
                                                   {140, 86, 75, 255},
                                                   {227, 119, 194, 255},
                                                   {127, 127, 127, 255},
                                                   {188, 189, 34, 255},
                                                   {23, 190, 207, 255}}};

inline Color robot_colour(std::size_t agent) { return palette[agent % palette.size()]; }

}  // namespace ascari::traffic

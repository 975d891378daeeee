// The message types the echo_world test plugin and the chatter_law share with it.
#pragma once

#include <cereal/types/map.hpp>
#include <cereal/types/string.hpp>
#include <cereal/types/vector.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ascari_test {

struct Chat {
  std::uint64_t step = 0;
  std::string from;
  std::vector<double> payload;
  std::map<std::string, std::vector<int>> nested;
  template <class Archive> void serialize(Archive& a) { a(step, from, payload, nested); }
};

// What echo_world publishes at each control step.
struct Echo {
  std::uint64_t step = 0;
  std::uint64_t chats_heard = 0;  // by the world, so far
  double first_x = 0;             // the true x of the world's first agent
  template <class Archive> void serialize(Archive& a) { a(step, chats_heard, first_x); }
};

}  // namespace ascari_test

// Lists written as one text with a separator: "a,b,c" (agent names), "/x:/y" (search paths).
#pragma once

#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

namespace ascari {

// The non-empty items of `list` between separators.
inline std::vector<std::string> split_list(std::string_view list, char separator) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t end = std::min(list.find(separator, start), list.size());
    if (end > start) out.emplace_back(list.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

}  // namespace ascari

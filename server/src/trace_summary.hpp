// ascari-trace: what a --trace file says, summed up: delivery ratio overall, per channel stage
// (drops by reason), over time, by distance, and per link (the worst first).
#pragma once

#include <istream>
#include <string>

namespace ascari {

struct TraceSummaryOptions {
  double bin = 1.0;           // seconds per line of the over-time table
  std::size_t links = 10;     // how many links to list, lowest delivery ratio first
  double distance_bin = 1.0;  // metres per line of the by-distance table
};

// Throws std::runtime_error naming the file and line of a line that is not a trace line.
std::string summarise_trace(std::istream& in, const std::string& file, const TraceSummaryOptions& options);

}  // namespace ascari

// ascari-trace: sums up a trace written by ascari-server --trace. docs/communication.md
#include "trace_summary.hpp"

#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"ASCARI trace summary: delivery ratio overall, per channel stage, over time and per link, from ascari-server --trace FILE."};
  std::string file;
  ascari::TraceSummaryOptions options;
  app.add_option("TRACE", file, "the trace (CSV)")->required()->check(CLI::ExistingFile);
  app.add_option("--bin", options.bin, "seconds per line of the over-time table")->default_str("1")->check(CLI::PositiveNumber);
  app.add_option("--distance-bin", options.distance_bin, "metres per line of the by-distance table")
      ->default_str("1")
      ->check(CLI::PositiveNumber);
  app.add_option("--links", options.links, "how many links to list, lowest delivery ratio first")->default_str("10");
  CLI11_PARSE(app, argc, argv);
  std::ifstream in(file);
  try {
    std::cout << ascari::summarise_trace(in, file, options);
  } catch (const std::exception& e) {
    std::cerr << "ascari-trace: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

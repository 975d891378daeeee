#include "trace_summary.hpp"

#include "csv.hpp"
#include "trace_writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <vector>

namespace ascari {

namespace {

struct Counts {
  std::uint64_t sent = 0, delivered = 0, dropped = 0;
  double ratio() const { return delivered + dropped ? 100.0 * static_cast<double>(delivered) / static_cast<double>(delivered + dropped) : 0.0; }
};

}  // namespace

std::string summarise_trace(std::istream& in, const std::string& file, const TraceSummaryOptions& options) {
  const std::string expected_header = trace_header;
  const std::size_t fields = static_cast<std::size_t>(std::count(expected_header.begin(), expected_header.end(), ',')) + 1;
  std::string line;
  if (!std::getline(in, line) || line != expected_header)
    throw std::runtime_error(file + ":1: not an ASCARI trace (expected the header " + expected_header + ")");
  Counts total;
  std::map<std::string, std::map<std::string, std::uint64_t>> stages;  // stage -> reason -> drops
  std::map<long long, Counts> bins;
  std::map<std::pair<std::string, std::string>, Counts> links;
  std::map<long long, Counts> distances;  // by distance bin
  for (std::size_t number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::vector<std::string> f = csv_fields(line);
    if (f.size() != fields) throw std::runtime_error(fmt::format("{}:{}: expected {} fields, got {}", file, number, fields, f.size()));
    const auto number_in = [&](std::size_t field, const char* what) {
      try {
        return std::stod(f[field]);
      } catch (const std::exception&) {
        throw std::runtime_error(fmt::format("{}:{}: {} '{}' is not a number", file, number, what, f[field]));
      }
    };
    const double time = number_in(0, "time");
    Counts& bin = bins[static_cast<long long>(std::floor(time / options.bin))];
    const std::string& event = f[2];
    if (event == "sent") {
      ++total.sent;
      ++bin.sent;
    } else if (event == "delivered" || event == "dropped") {
      const bool delivered = event == "delivered";
      Counts& link = links[{f[6], f[7]}];
      (delivered ? total.delivered : total.dropped) += 1;
      (delivered ? bin.delivered : bin.dropped) += 1;
      (delivered ? link.delivered : link.dropped) += 1;
      if (!delivered) ++stages[f[10]][f[11]];
      if (!f[12].empty()) {
        Counts& at = distances[static_cast<long long>(std::floor(number_in(12, "distance") / options.distance_bin))];
        (delivered ? at.delivered : at.dropped) += 1;
      }
    } else {
      throw std::runtime_error(fmt::format("{}:{}: unknown event '{}' (expected sent, delivered or dropped)", file, number, event));
    }
  }

  std::string out = fmt::format("{}: {} messages sent; {} (message, receiver) pairs: {} delivered ({:.1f} %), {} dropped\n", file, total.sent,
                                total.delivered + total.dropped, total.delivered, total.ratio(), total.dropped);
  if (!stages.empty()) {
    out += "drops by stage:\n";
    for (const auto& [stage, reasons] : stages) {
      std::uint64_t n = 0;
      std::string detail;
      for (const auto& [reason, count] : reasons) {
        n += count;
        detail += fmt::format("  {} {}", reason, count);
      }
      out += fmt::format("  {:<16} {:>8} {}\n", stage, n, detail);
    }
  }
  out += fmt::format("over time (bins of {} s):\n", options.bin);
  for (const auto& [k, c] : bins)
    out += fmt::format("  [{}, {}) s  sent {:>7}  delivered {:>8}  dropped {:>8}  ratio {:5.1f} %\n", static_cast<double>(k) * options.bin,
                       static_cast<double>(k + 1) * options.bin, c.sent, c.delivered, c.dropped, c.ratio());
  if (!distances.empty()) {
    out += fmt::format("by distance (bins of {} m):\n", options.distance_bin);
    for (const auto& [k, c] : distances)
      out += fmt::format("  [{}, {}) m  delivered {:>8}  dropped {:>8}  ratio {:5.1f} %\n", static_cast<double>(k) * options.distance_bin,
                         static_cast<double>(k + 1) * options.distance_bin, c.delivered, c.dropped, c.ratio());
  }
  std::vector<std::pair<std::pair<std::string, std::string>, Counts>> worst(links.begin(), links.end());
  std::stable_sort(worst.begin(), worst.end(), [](const auto& a, const auto& b) { return a.second.ratio() < b.second.ratio(); });
  if (worst.size() > options.links) worst.resize(options.links);
  out += fmt::format("links (sender -> receiver), {} lowest delivery ratio first:\n", worst.size());
  for (const auto& [link, c] : worst)
    out += fmt::format("  {} -> {}  offered {}  delivered {}  ratio {:.1f} %\n", link.first, link.second, c.delivered + c.dropped, c.delivered,
                       c.ratio());
  return out;
}

}  // namespace ascari

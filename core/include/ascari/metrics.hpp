// Named figures a plugin reports about its run: the server adds them to the --stats JSON under
// "metrics", and ascari-sweep puts them in its results table, one column each. A control law
// reports through agent.metrics() (see control_law.hpp):
//
//   agent.metrics().set("arrival_time", step.time());        // a value: the last one set counts
//   agent.metrics().add("messages_resent");                  // a counter: adds up
//   agent.metrics().sample("error", step.time(), error);     // a time series
//
// Values of the same name from every agent are summarised per run (sum, mean, min, max);
// series are kept per agent. Names are letters, digits, '_' and '.', starting with a letter.
#pragma once

#include <cctype>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ascari {

class Metrics {
public:
  struct Series {
    std::string name;
    std::vector<std::pair<double, double>> samples;  // (time, value)
  };

  void set(std::string_view name, double value) { value_slot(name) = value; }
  void add(std::string_view name, double amount = 1.0) { value_slot(name) += amount; }
  void sample(std::string_view name, double time, double value) {
    for (Series& s : series_)
      if (s.name == name) {
        s.samples.emplace_back(time, value);
        return;
      }
    series_.push_back({checked(name), {{time, value}}});
  }

  // For the host: what was reported, in the order first reported.
  const std::vector<std::pair<std::string, double>>& values() const { return values_; }
  const std::vector<Series>& series() const { return series_; }
  bool empty() const { return values_.empty() && series_.empty(); }
  void clear() {
    values_.clear();
    series_.clear();
  }

  static bool valid_name(std::string_view name) {
    if (name.empty() || !std::isalpha(static_cast<unsigned char>(name.front()))) return false;
    for (const char c : name)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '.') return false;
    return true;
  }

private:
  static std::string checked(std::string_view name) {
    if (!valid_name(name))
      throw std::invalid_argument("metric name '" + std::string(name) +
                                  "': expected letters, digits, '_' and '.', starting with a letter");
    return std::string(name);
  }
  double& value_slot(std::string_view name) {
    for (auto& [n, v] : values_)
      if (n == name) return v;
    return values_.emplace_back(checked(name), 0.0).second;
  }

  std::vector<std::pair<std::string, double>> values_;
  std::vector<Series> series_;
};

}  // namespace ascari

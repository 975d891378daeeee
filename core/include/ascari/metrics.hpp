// Named figures a plugin reports about its run: the server adds them to the --stats JSON under
// "metrics", and ascari-sweep puts them in its results table, one column each. A control law
// reports through agent.metrics() (see control_law.hpp):
//
//   agent.metrics().set("arrival_time", step.time());        // a value: the last one set counts
//   agent.metrics().add("messages_resent");                  // a counter: adds up
//   agent.metrics().sample("error", step.time(), error);     // a time series
//   agent.metrics().watch("beacons_sent", sent_);            // a member of the law, read when reported
//
// Values of the same name from every agent are summarised per run (sum, mean, min, max);
// series are kept per agent. Names are letters, digits, '_' and '.', starting with a letter.
#pragma once

#include <cctype>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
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
  // A value the law keeps up to date itself, typically a counter among its members: read
  // whenever the metrics are, so that it costs nothing at a step. For what changes at every
  // step or broadcast of thousands of agents, where even set() is a cache miss. `value` must
  // live as long as the law (a member); set() and add() of the same name have no effect after.
  template <class Number>
    requires std::is_arithmetic_v<Number>
  void watch(std::string_view name, const Number& value) {
    watched_.push_back({value_index(name), &value, [](const void* v) { return static_cast<double>(*static_cast<const Number*>(v)); }});
  }

  // For the host: what was reported, in the order first reported.
  const std::vector<std::pair<std::string, double>>& values() const {
    for (const Watch& w : watched_) values_[w.index].second = w.read(w.value);
    return values_;
  }
  const std::vector<Series>& series() const { return series_; }
  bool empty() const { return values_.empty() && series_.empty(); }
  void clear() {
    values_.clear();
    series_.clear();
    watched_.clear();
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
  std::size_t value_index(std::string_view name) {
    for (std::size_t k = 0; k < values_.size(); ++k)
      if (values_[k].first == name) return k;
    values_.emplace_back(checked(name), 0.0);
    return values_.size() - 1;
  }
  double& value_slot(std::string_view name) { return values_[value_index(name)].second; }

  struct Watch {
    std::size_t index;  // in values_
    const void* value;
    double (*read)(const void*);
  };

  mutable std::vector<std::pair<std::string, double>> values_;  // the watched ones brought up to date when read
  std::vector<Series> series_;
  std::vector<Watch> watched_;
};

}  // namespace ascari

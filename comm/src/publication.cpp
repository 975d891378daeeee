#include "publication.hpp"

#include <cmath>
#include <cstring>

namespace ascari {

namespace {
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }  // NaN equals NaN
}  // namespace

void PublicationTracker::collect(const Publisher& law, wire::Publication& out) {
  out.clear();
  const std::deque<Drawing>& layers = law.drawings().layers();
  layer_revisions_.resize(layers.size(), ~std::uint64_t{0});
  for (std::size_t k = 0; k < layers.size(); ++k)
    if (layers[k].revision() != layer_revisions_[k]) {
      layer_revisions_[k] = layers[k].revision();
      out.layers.push_back({layers[k].name(), layers[k].shapes()});
    }

  const auto& values = law.metrics().values();
  if (values.size() < values_sent_.size()) values_sent_.clear();  // cleared by a reset: all again
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k < values_sent_.size() && same_bits(values_sent_[k], values[k].second)) continue;
    out.values.push_back({values[k].first, values[k].second});
    if (k < values_sent_.size()) values_sent_[k] = values[k].second;
    else values_sent_.push_back(values[k].second);
  }

  const std::vector<Metrics::Series>& series = law.metrics().series();
  if (series.size() < samples_sent_.size()) samples_sent_.clear();
  samples_sent_.resize(series.size(), 0);
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& samples = series[k].samples;
    if (samples.size() < samples_sent_[k]) samples_sent_[k] = 0;
    if (samples.size() == samples_sent_[k]) continue;
    wire::MetricSamples& s = out.series.emplace_back();
    s.name = series[k].name;
    for (std::size_t j = samples_sent_[k]; j < samples.size(); ++j) s.samples.push_back({samples[j].first, samples[j].second});
    samples_sent_[k] = samples.size();
  }
}

std::string shape_fault(const Shape& s) {
  if (s.kind < Shape::Kind::points || s.kind > Shape::Kind::text) return "shape kind " + std::to_string(static_cast<int>(s.kind));
  const bool many = s.kind == Shape::Kind::points || s.kind == Shape::Kind::polyline || s.kind == Shape::Kind::polygon;
  if (many ? s.points.empty() : s.points.size() != 1) return "a shape with " + std::to_string(s.points.size()) + " points";
  if (!std::isfinite(s.size) || !std::isfinite(s.radius)) return "a shape of non-finite size";
  return {};
}

void apply(const wire::Publication& publication, Publisher& copy) {
  for (const wire::DrawingLayer& layer : publication.layers) {
    Drawing& d = copy.drawings().layer(layer.name);
    d.clear();
    for (const Shape& s : layer.shapes) {
      if (const std::string fault = shape_fault(s); !fault.empty()) throw wire::ProtocolError(fault + " in drawing layer '" + layer.name + "'");
      d.shape(s);
    }
  }
  try {
    for (const wire::MetricValue& v : publication.values) copy.metrics().set(v.name, v.value);
    for (const wire::MetricSamples& s : publication.series)
      for (const wire::MetricSample& sample : s.samples) copy.metrics().sample(s.name, sample.time, sample.value);
  } catch (const std::invalid_argument& e) {
    throw wire::ProtocolError(e.what());
  }
}

}  // namespace ascari

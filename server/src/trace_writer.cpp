#include "trace_writer.hpp"

#include "csv.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace ascari {

TraceWriter::TraceWriter(const std::filesystem::path& file, const StateDatabase& database, const MessageStats& stats, double time_step)
    : file_(std::fopen(file.c_str(), "wb")), path_(file.string()), time_step_(time_step) {
  if (!file_) throw std::runtime_error("cannot write the trace file " + path_ + ": " + std::strerror(errno));
  for (std::size_t i = 0; i < database.size(); ++i) agents_.push_back(csv_field(database.agent(i).name));
  // "1:drop" is the second stage of the default chain; "telemetry/0:radio" the first of topic telemetry's own.
  for (std::size_t k = 0; k < stats.stages.size(); ++k) {
    const StageStats& stage = stats.stages[k];
    std::size_t place = 0;
    while (place < k && stats.stages[k - place - 1].topic == stage.topic) ++place;
    stages_.push_back(csv_field((stage.topic.empty() ? "" : stage.topic + "/") + std::to_string(place) + ":" + stage.label()));
  }
  buffer_ = std::string(trace_header) + "\n";
  flush();
}

TraceWriter::~TraceWriter() {
  try {
    flush();
  } catch (...) {
    // Reported by an explicit flush(); a destructor must not throw.
  }
  std::fclose(file_);
}

void TraceWriter::write(std::span<const MessageEvent> events) {
  static const char* const kinds[] = {"sent", "delivered", "dropped"};
  for (const MessageEvent& e : events) {
    const bool delivered = e.kind == MessageEvent::Kind::delivered;
    fmt::format_to(std::back_inserter(buffer_), "{},{},{},{},{},{},{},{},{},", static_cast<double>(e.step) * time_step_, e.step,
                   kinds[static_cast<int>(e.kind)], e.message, csv_field(e.topic), csv_field(e.type), agents_[e.sender], agents_[e.receiver],
                   e.bytes);
    if (delivered) fmt::format_to(std::back_inserter(buffer_), "{}", static_cast<double>(e.step - e.sent_step) * time_step_);
    buffer_ += ',';
    if (e.kind == MessageEvent::Kind::dropped) buffer_ += stages_[static_cast<std::size_t>(e.stage)] + "," + csv_field(e.reason);
    else buffer_ += ',';
    buffer_ += ',';
    const double distance = e.reception.distance();
    if (e.kind != MessageEvent::Kind::sent && std::isfinite(distance)) fmt::format_to(std::back_inserter(buffer_), "{}", distance);
    buffer_ += ',';
    if (std::isfinite(e.reception.rssi)) fmt::format_to(std::back_inserter(buffer_), "{}", e.reception.rssi);
    buffer_ += '\n';
  }
  if (buffer_.size() > (1u << 20)) flush();
}

void TraceWriter::flush() {
  if (buffer_.empty()) return;
  const std::size_t size = buffer_.size();
  const std::size_t written = std::fwrite(buffer_.data(), 1, size, file_);
  buffer_.clear();
  if (written != size || std::fflush(file_) != 0) throw std::runtime_error("writing the trace file " + path_ + " failed: " + std::strerror(errno));
}

}  // namespace ascari

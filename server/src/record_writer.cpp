#include "record_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <stdexcept>

namespace ascari {

RecordWriter::RecordWriter(const std::filesystem::path& file, const WorldConfig& world)
    : file_(std::fopen(file.c_str(), "wb")), path_(file.string()) {
  if (!file_) throw std::runtime_error("cannot write the record file " + path_ + ": " + std::strerror(errno));
  const std::vector<std::string> names = world.all_state_names();
  buffer_ = "t,agent";
  for (const std::string& n : names) buffer_ += "," + n;
  buffer_ += "\n";
  for (const AgentConfig& a : world.agents) {
    const std::vector<std::string>& own = world.behaviors[a.behavior].states;
    std::vector<int>& map = columns_.emplace_back();
    for (const std::string& n : names) {
      const auto it = std::find(own.begin(), own.end(), n);
      map.push_back(it == own.end() ? -1 : static_cast<int>(it - own.begin()));
    }
  }
  flush();
}

RecordWriter::~RecordWriter() {
  try {
    flush();
  } catch (...) {
    // Reported by an explicit flush(); a destructor must not throw.
  }
  std::fclose(file_);
}

void RecordWriter::append(double x) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, x);
  buffer_.append(text, result.ptr);
}

void RecordWriter::write(const StateDatabase& database) {
  for (std::size_t i = 0; i < database.size(); ++i) {
    append(database.time());
    buffer_ += ',';
    buffer_ += database.agent(i).name;
    const std::span<const double> x = database.state(i);
    for (int column : columns_[i]) {
      buffer_ += ',';
      if (column >= 0) append(x[static_cast<std::size_t>(column)]);
    }
    buffer_ += '\n';
  }
  if (buffer_.size() > (1u << 20)) flush();
}

void RecordWriter::flush() {
  if (buffer_.empty()) return;
  const std::size_t size = buffer_.size();
  const std::size_t written = std::fwrite(buffer_.data(), 1, size, file_);
  buffer_.clear();
  if (written != size || std::fflush(file_) != 0)
    throw std::runtime_error("writing the record file " + path_ + " failed: " + std::strerror(errno));
}

}  // namespace ascari

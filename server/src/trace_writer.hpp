// --trace FILE: one CSV line per message event, written as the run goes (docs/communication.md,
// "Per-message traces"):
//
//   time,step,event,message,topic,type,sender,receiver,bytes,delay,stage,reason,distance,rssi
//
// `event` is sent, delivered or dropped; a sent line has the sender as receiver; `delay`
// (seconds) is on delivered lines, `stage` ("index:plugin", "TOPIC/index:plugin" in a topic's
// own chain) and `reason` on dropped ones. `distance` (m, from the states the channel saw) is on
// delivered and dropped lines when both agents have x and y; `rssi` (dBm) where a stage set one.
// `time` and `step` are when it happened: sending and dropping at the sending step, delivery
// at the step the message became readable.
#pragma once

#include "message_router.hpp"
#include "state_database.hpp"

#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace ascari {

inline constexpr const char* trace_header = "time,step,event,message,topic,type,sender,receiver,bytes,delay,stage,reason,distance,rssi";

class TraceWriter {
public:
  // Throws std::runtime_error naming the file when it cannot be written.
  TraceWriter(const std::filesystem::path& file, const StateDatabase& database, const MessageStats& stats, double time_step);
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  void write(std::span<const MessageEvent> events);
  void flush();  // throws std::runtime_error when writing failed

private:
  std::FILE* file_;
  std::string path_;
  std::vector<std::string> agents_;  // names by id, CSV-quoted
  std::vector<std::string> stages_;  // "index:plugin" by stage
  double time_step_;
  std::string buffer_;
};

}  // namespace ascari

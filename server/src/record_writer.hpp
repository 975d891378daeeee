// The --record CSV: header `t,agent,<state names>` (the union over behaviours; a state an
// agent's behaviour lacks is an empty cell), one row per agent per record period. Numbers are
// written as the shortest text that reads back exactly, so equal runs give equal bytes.
#pragma once

#include "state_database.hpp"

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace ascari {

class RecordWriter {
public:
  RecordWriter(const std::filesystem::path& file, const WorldConfig& world);  // throws std::runtime_error
  ~RecordWriter();
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  // One row per agent at the database's current time.
  void write(const StateDatabase& database);
  void flush();

private:
  void append(double x);

  std::FILE* file_;
  std::string path_;
  std::string buffer_;
  std::vector<std::vector<int>> columns_;  // per agent: state index for each column, or -1
};

}  // namespace ascari

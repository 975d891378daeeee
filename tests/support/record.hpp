// Reading the CSV files runs write: the server's --record (t, agent, states) and a real
// agent's own --record (t, states, commands).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace ascari::test {

// One row: column -> value; an empty cell is NaN.
using CsvRow = std::map<std::string, double>;

// A CSV file of numbers with a header line.
std::vector<CsvRow> read_csv(const std::string& path);
// The server's record: per agent, its rows (every column but `agent`).
std::map<std::string, std::vector<CsvRow>> read_record(const std::string& path);
// The first line where two texts (records) differ, with both lines, or "" when they are equal:
// what a failing byte-for-byte comparison of two records reports, instead of both whole.
std::string first_difference(const std::string& a, const std::string& b);

}  // namespace ascari::test

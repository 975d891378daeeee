#include "record.hpp"

#include "process.hpp"

#include <cmath>
#include <sstream>

namespace ascari::test {

namespace {
std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

// Rows of the file, each with the text of the `text_column` (if any) beside its numbers.
template <class Visit>
void for_each_row(const std::string& path, const std::string& text_column, Visit&& visit) {
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> columns = cells_of(line);
  while (std::getline(in, line)) {
    std::vector<std::string> cells = cells_of(line);
    cells.resize(columns.size());
    CsvRow row;
    std::string text;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (columns[c] == text_column) {
        text = cells[c];
      } else {
        row[columns[c]] = cells[c].empty() ? std::nan("") : std::stod(cells[c]);
      }
    }
    visit(text, std::move(row));
  }
}
}  // namespace

std::vector<CsvRow> read_csv(const std::string& path) {
  std::vector<CsvRow> rows;
  for_each_row(path, {}, [&](const std::string&, CsvRow row) { rows.push_back(std::move(row)); });
  return rows;
}

std::map<std::string, std::vector<CsvRow>> read_record(const std::string& path) {
  std::map<std::string, std::vector<CsvRow>> rows;
  for_each_row(path, "agent", [&](const std::string& agent, CsvRow row) { rows[agent].push_back(std::move(row)); });
  return rows;
}

std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream in_a(a), in_b(b);
  std::string line_a, line_b;
  for (int line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(in_a, line_a)), more_b = static_cast<bool>(std::getline(in_b, line_b));
    if (!more_a && !more_b) return "";
    if (more_a != more_b || line_a != line_b)
      return "line " + std::to_string(line) + ": " + (more_a ? "'" + line_a + "'" : "the end") + " against " +
             (more_b ? "'" + line_b + "'" : "the end");
  }
}

}  // namespace ascari::test

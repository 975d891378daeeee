// Errors and warnings about input files, always carrying file:line:column.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ascari {

struct SourceLocation {
  std::string file;
  int line = 0;    // 1-based; 0 when unknown
  int column = 0;  // 1-based

  std::string str() const;
  SourceLocation shifted(int columns) const { return {file, line, column + columns}; }
};

// A config the simulator cannot run: what() is "file:line:column: message".
class ConfigError : public std::runtime_error {
public:
  ConfigError(const SourceLocation& where, const std::string& message)
      : std::runtime_error(where.str() + ": " + message), where_(where) {}
  // A message that already starts with its place (e.g. a ParameterError's "file:line:column: ...").
  explicit ConfigError(const std::string& located_message) : std::runtime_error(located_message) {}
  const SourceLocation& where() const { return where_; }

private:
  SourceLocation where_;
};

// The closest candidate within a small edit distance (case-insensitive), or empty: the
// "did you mean" of a misspelt key or name.
std::string closest_match(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace ascari

// Reads a world config (yaml-cpp) into a WorldConfig, with a file:line:column error for
// everything that is wrong. Accepts the paper's printed layout (a list whose item holds
// `WORLD:` with empty value beside BEHAVIORS, DYNAMIC_MAP and AGENTS) and the nested one
// (`WORLD:` a mapping holding them).
#include "endpoint.hpp"
#include "name_list.hpp"
#include "random.hpp"
#include "world.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

namespace ascari {

namespace {

const std::vector<std::string> world_keys = {"BEHAVIORS", "DYNAMIC_MAP",   "AGENTS",        "TIME_STEP", "INTEGRATOR",
                                             "SEED",      "DURATION",      "CONTROL_PERIOD", "RECORD_PERIOD",
                                             "PROCESS",   "ON_AGENT_FAILURE", "COMMUNICATION", "STATE_TIMEOUT", "OBSTACLES",
                                             "COLLISION_DISTANCE", "WORLD_PLUGINS"};
const std::vector<std::string> behavior_keys = {"name", "states", "control_commands", "DYNAMIC_MAP", "dynamics"};
const std::vector<std::string> agent_keys = {"agent",     "BEHAVIOR",   "INITIAL", "COMMUNICATION_AREA", "SIMULATED",
                                             "CONTROLLER", "COUNT",     "PROCESS", "ADDRESS",            "ROBOT"};
// muparser's built-in functions and the ones expression.cpp adds, for "did you mean".
const std::vector<std::string> function_names = {"sin",  "cos",   "tan",   "asin",  "acos",  "atan",  "sinh", "cosh",
                                                 "tanh", "asinh", "acosh", "atanh", "log2",  "log10", "log",  "ln",
                                                 "exp",  "sqrt",  "sign",  "rint",  "abs",   "min",   "max",  "sum",
                                                 "avg",  "atan2", "hypot", "fmod",  "floor", "ceil",  "wrap"};
const std::vector<std::string> builtin_constants = {"pi", "_pi", "_e"};
// Names an expression gives a meaning of its own: no world variable, state or command may take them.
const std::vector<std::pair<std::string, std::string>> reserved_names = {
    {"t", "the time in the dynamics"},
    {"i", "the COUNT index in INITIAL and agent parameters"},
    {"pi", "the built-in constant pi"},
    {"rand", "the function rand(a, b)"}};

struct Field {
  std::string key;
  YAML::Node key_node;
  YAML::Node value;
};

class Loader {
public:
  Loader(std::string file, std::filesystem::path directory, const LoadOverrides& overrides)
      : file_(std::move(file)), overrides_(overrides) {
    world_.file = file_;
    world_.directory = std::move(directory);
  }

  WorldConfig load(const std::string& text) {
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) lines_.push_back(std::move(line));
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw ConfigError(at(e.mark), "invalid YAML: " + e.msg + yaml_hint(e.msg));
    }
    const std::vector<Field> fields = world_fields(root);
    read_world_variables(fields);  // first, so that the settings may use them too
    read_settings(fields);
    read_behaviors(fields);
    read_agents(fields);
    read_communication(fields);
    world_.sender_names = world_.agent_names;
    read_world_plugins(fields);
    read_obstacles(fields);
    return std::move(world_);
  }

private:
  // ---- locations and messages ------------------------------------------------------------
  SourceLocation at(const YAML::Mark& m) const {
    if (m.is_null()) return {file_, 0, 0};
    return {file_, m.line + 1, m.column + 1};
  }
  SourceLocation at(const YAML::Node& n) const {
    // yaml-cpp marks an empty value (`key:` and nothing) at the token after it, often on the
    // next line; such values are reported at their key instead.
    if (n.IsNull() && !n.Mark().is_null())
      if (const auto key = empty_value_key_.find(n.Mark().pos); key != empty_value_key_.end()) return key->second;
    return at(n.Mark());
  }
  // Where the text of a scalar starts (after its opening quote, if quoted).
  SourceLocation text_at(const YAML::Node& n) const { return locate(n, 0); }
  // Where character `offset` of a scalar's text is in the file. Follows the source text, so
  // that quotes, tags, '' and \ escapes and continuation lines are counted right.
  SourceLocation locate(const YAML::Node& n, int offset) const {
    const SourceLocation start = at(n);
    if (n.IsScalar()) offset = std::clamp(offset, 0, static_cast<int>(n.Scalar().size()));
    if (!n.IsScalar() || start.line <= 0 || start.line > static_cast<int>(lines_.size())) return start.shifted(offset);
    std::size_t line = static_cast<std::size_t>(start.line - 1);
    std::size_t column = static_cast<std::size_t>(start.column - 1);
    const auto current = [&]() -> int {
      if (line >= lines_.size()) return -1;
      return column < lines_[line].size() ? static_cast<unsigned char>(lines_[line][column]) : '\n';
    };
    const auto advance = [&] {
      if (column < lines_[line].size()) {
        ++column;
      } else {
        ++line;
        column = 0;
      }
    };
    const auto skip_token = [&] {  // a tag (!!str) or an anchor (&a) before the text
      while (current() != -1 && current() != ' ' && current() != '\n') advance();
      while (current() == ' ') advance();
    };
    while (current() == '!' || current() == '&') skip_token();
    int quote_shift = 0;
    if (current() == '|' || current() == '>') {  // block scalar: the text starts on the next line
      ++line;
      column = 0;
    } else if (current() == '\'' || current() == '"') {
      advance();
      quote_shift = 1;
    }
    const std::string& text = n.Scalar();
    for (std::size_t k = 0;;) {
      if (k == static_cast<std::size_t>(offset)) return {file_, static_cast<int>(line) + 1, static_cast<int>(column) + 1};
      const int c = current();
      if (k >= text.size() || c == -1) break;
      if (c == '\n' && text[k] == ' ') {  // a line break folded into a space: skip the next line's indentation
        advance();
        while (current() == ' ' || current() == '\t') advance();
        ++k;
        continue;
      }
      if (c == static_cast<unsigned char>(text[k])) {
        ++k;
      } else if (c != ' ' && c != '\t' && c != '\r' && c != '\n' && c != '\\' && c != '\'' && c != '"') {
        break;  // an escape sequence this walk does not follow: fall back to counting from the start
      }
      advance();
    }
    return at(n).shifted(quote_shift + offset);
  }
  // Another place in the same file, for a message: "line:column" (the file is named already).
  std::string place(const SourceLocation& where) const { return place(where.str()); }
  std::string place(const std::string& where) const {
    return where.starts_with(file_ + ":") ? where.substr(file_.size() + 1) : where;
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& message) const { throw ConfigError(at(n), message); }
  void warn(const YAML::Node& n, const std::string& message) { world_.warnings.push_back(at(n).str() + ": warning: " + message); }

  static std::string suggestion(const std::string& word, const std::vector<std::string>& candidates) {
    const std::string best = closest_match(word, candidates);
    return best.empty() || best == word ? "" : "; did you mean '" + best + "'?";
  }
  // For a missing required key: a present key that looks like a misspelling of it.
  std::string misspelt(const std::vector<Field>& fields, const std::string& wanted) const {
    for (const Field& f : fields)
      if (f.key != wanted && closest_match(f.key, {wanted}) == wanted)
        return "; did you mean '" + wanted + "' for '" + f.key + "' at " + place(at(f.key_node)) + "?";
    return "";
  }
  // yaml-cpp's messages are terse; a word on the usual cause.
  static std::string yaml_hint(const std::string& message) {
    if (message.find("tab") != std::string::npos) return " (indent with spaces: YAML does not allow tabs)";
    if (message == "illegal map value")
      return " (a 'key: value' where none may start: check the indentation, and quote a value containing ': ')";
    if (message.starts_with("end of map not found") || message.starts_with("end of sequence not found"))
      return " (check the indentation of this line against the lines above)";
    if (message.starts_with("end of sequence flow not found")) return " (a '[' without its ']')";
    if (message.starts_with("end of map flow not found")) return " (a '{' without its '}')";
    return "";
  }

  // A muparser complaint made readable: an unknown name is spelt out with what may be used
  // there (and a "did you mean"), and muparser's "at position N" is dropped, since the
  // reported column already points at that place.
  using Notes = std::vector<std::pair<std::string, std::string>>;  // name, why it may not be used here
  std::string explain(const ExpressionError& e, const std::string& expression, const std::vector<std::string>& known,
                      const std::string& usable, const Notes& notes = {}) const {
    const std::size_t position = static_cast<std::size_t>(std::max(0, e.position()));
    if (position < expression.size() && (std::isalpha(static_cast<unsigned char>(expression[position])) || expression[position] == '_')) {
      std::size_t end = position;
      while (end < expression.size() && (std::isalnum(static_cast<unsigned char>(expression[end])) || expression[end] == '_')) ++end;
      const std::string name = expression.substr(position, end - position);
      std::size_t next = end;
      while (next < expression.size() && expression[next] == ' ') ++next;
      const bool called = next < expression.size() && expression[next] == '(';
      if (std::find(known.begin(), known.end(), name) == known.end() &&
          std::find(function_names.begin(), function_names.end(), name) == function_names.end()) {
        if (called) {
          if (name == "rand") return "rand(a, b) may only be used in INITIAL and in agent parameters";
          return "unknown function '" + name + "'" + suggestion(name, function_names);
        }
        for (const auto& [noted, why] : notes)
          if (noted == name) return why;
        if (const Value* v = world_.world.find(name); v && !v->is_number())
          return "the world variable '" + name + "' (at " + place(v->where()) + ") is " +
                 (v->is_scalar() ? "the text '" + v->as_string() + "'" : v->is_list() ? std::string("a list") : std::string("a mapping")) +
                 ", not a number";
        return "unknown name '" + name + "' (" + usable + ")" + suggestion(name, known);
      }
    }
    std::string message = e.what();
    if (message.starts_with("expected one expression")) return "a ',' outside parentheses separates two expressions; expected one";
    for (const char* marker : {" found at position", " at expression position", " at position"})
      if (const std::size_t cut = message.find(marker); cut != std::string::npos) message.erase(cut);
    while (!message.empty() && (message.back() == '.' || message.back() == ' ')) message.pop_back();
    if (!message.empty()) message[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(message[0])));
    return message;
  }
  // Where in the expression the error is: muparser's position, or the ',' that splits it in two.
  static int error_position(const ExpressionError& e, const std::string& expression) {
    if (std::string_view(e.what()).starts_with("expected one expression")) {
      int depth = 0;
      for (std::size_t k = 0; k < expression.size(); ++k) {
        if (expression[k] == '(') ++depth;
        else if (expression[k] == ')') --depth;
        else if (expression[k] == ',' && depth == 0) return static_cast<int>(k);
      }
    }
    return e.position();
  }
  // The numeric world variables, for messages.
  std::vector<std::string> world_variable_names() const {
    std::vector<std::string> out;
    for (const auto& [name, value] : world_.constants) out.push_back(name);
    return out;
  }
  static std::string join(const std::vector<std::string>& names, const char* separator = ", ") {
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "" : separator) + n;
    return out;
  }
  // What a node is, for "expected ..., got <kind>": a scalar shows its text.
  static std::string kind_of(const YAML::Node& n) {
    switch (n.Type()) {
      case YAML::NodeType::Null: return "nothing";
      case YAML::NodeType::Scalar: {
        const std::string& text = n.Scalar();
        if (text.empty()) return "an empty text";
        return "'" + (text.size() > 40 ? text.substr(0, 37) + "..." : text) + "'";
      }
      case YAML::NodeType::Sequence: return "a list";
      case YAML::NodeType::Map: return "a mapping";
      default: return "an undefined value";
    }
  }

  // ---- typed reads ------------------------------------------------------------------------
  std::string scalar(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + ": expected a single value (a text or a number), got " + kind_of(n));
    return n.Scalar();
  }
  // A number, or an expression over the numeric world variables (and `extra`).
  double number(const YAML::Node& n, const std::string& what, const NamedValues& extra = {},
                RandomStream* random = nullptr, const Notes& notes = {}) const {
    if (!n.IsScalar()) fail(n, what + ": expected a number or an expression, got " + kind_of(n));
    const std::string text = n.Scalar();
    if (std::optional<double> x = plain_number(text)) return *x;
    NamedValues names = world_.constants;
    names.insert(names.end(), extra.begin(), extra.end());
    try {
      return evaluator_.evaluate(text, names, random);
    } catch (const ExpressionError& e) {
      throw ConfigError(locate(n, error_position(e, text)), what + ": expected a number or an expression, got '" + text + "': " +
                                                     explain(e, text, known_names(names, random), defined_text(names), notes));
    }
  }
  // The names an expression over `names` may use (for "did you mean"), and the same in words.
  static std::vector<std::string> known_names(const NamedValues& names, RandomStream* random) {
    std::vector<std::string> out = builtin_constants;
    for (const auto& [name, value] : names)
      if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
    if (random) out.push_back("rand");
    return out;
  }
  static std::string defined_text(const NamedValues& names) {
    std::vector<std::string> defined;
    for (const auto& [name, value] : names)
      if (std::find(defined.begin(), defined.end(), name) == defined.end()) defined.push_back(name);
    return defined.empty() ? "no variables are defined here" : "defined here: " + join(defined);
  }
  // A finite number written plainly (inf and nan are not numbers here).
  static std::optional<double> plain_number(const std::string& text) {
    double x = 0;
    const char* end = text.data() + text.size();
    const char* begin = text.data() + (text.starts_with('+') ? 1 : 0);
    if (begin == end || *begin == '+') return std::nullopt;
    auto [ptr, ec] = std::from_chars(begin, end, x);
    if (ec != std::errc() || ptr != end || !std::isfinite(x)) return std::nullopt;
    return x;
  }
  std::vector<std::string> names(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence()) fail(n, what + ": expected a list of names like [x, y], got " + kind_of(n));
    std::vector<std::string> out;
    for (const YAML::Node& item : n) {
      std::string name = scalar(item, what);
      if (!is_identifier(name)) fail(item, what + ": '" + name + "' is not a valid name (letters, digits, _; not starting with a digit)");
      if (std::find(out.begin(), out.end(), name) != out.end()) fail(item, what + ": '" + name + "' appears twice");
      out.push_back(std::move(name));
    }
    return out;
  }
  static bool is_identifier(const std::string& s) {
    if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
    return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
  }
  std::vector<Field> fields_of(const YAML::Node& map) const {
    std::vector<Field> out;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string key = scalar(it->first, "key");
      for (const Field& f : out)
        if (f.key == key) fail(it->first, "duplicate key '" + key + "' (first at " + place(at(f.key_node)) + ")");
      const YAML::Mark value_mark = it->second.Mark();
      if (it->second.IsNull() && !value_mark.is_null() && value_mark.line != it->first.Mark().line)
        empty_value_key_.emplace(value_mark.pos, at(it->first));
      out.push_back({key, it->first, it->second});
    }
    return out;
  }
  static const Field* find(const std::vector<Field>& fields, const std::string& key) {
    for (const Field& f : fields)
      if (f.key == key) return &f;
    return nullptr;
  }
  // A one-item list holding a mapping reads as that mapping (the paper writes INITIAL so).
  YAML::Node as_mapping(const YAML::Node& n, const std::string& what) const {
    if (n.IsMap()) return n;
    if (n.IsSequence() && n.size() == 1 && n[0].IsMap()) return n[0];
    fail(n, what + ": expected a mapping (or a one-item list holding one), got " + kind_of(n));
  }

  // Config values handed to plugins: scalars keep their text and, where it is a number or an
  // expression, its value.
  Value to_value(const YAML::Node& n, const NamedValues& names, RandomStream* random) const {
    const std::string where = at(n).str();
    switch (n.Type()) {
      case YAML::NodeType::Scalar: {
        Value::Scalar s{n.Scalar(), false, 0.0, {}};
        if (std::optional<double> x = plain_number(s.text)) {
          s.has_number = true;
          s.number = *x;
        } else if (!s.text.empty()) {
          try {
            s.number = evaluator_.evaluate(s.text, names, random);
            s.has_number = true;
          } catch (const ExpressionError& e) {
            s.number_error = explain(e, s.text, known_names(names, random), defined_text(names));
          }
        }
        return Value(std::move(s), where);
      }
      case YAML::NodeType::Sequence: {
        Value::List items;
        for (const YAML::Node& item : n) items.push_back(to_value(item, names, random));
        return Value(std::move(items), where);
      }
      case YAML::NodeType::Map: {
        Value::Map entries;
        for (const Field& f : fields_of(n)) entries.push_back({f.key, to_value(f.value, names, random)});
        return Value(std::move(entries), where);
      }
      default: return Value({}, where);
    }
  }

  // ---- the world --------------------------------------------------------------------------
  std::vector<Field> world_fields(const YAML::Node& root) const {
    std::vector<YAML::Node> maps;
    if (root.IsMap()) {
      maps.push_back(root);
    } else if (root.IsSequence()) {
      for (const YAML::Node& item : root) {
        if (!item.IsMap()) fail(item, "expected a mapping with WORLD, BEHAVIORS and AGENTS, got " + kind_of(item));
        maps.push_back(item);
      }
    } else {
      throw ConfigError({file_, 1, 1}, "expected a WORLD with BEHAVIORS and AGENTS, got " + kind_of(root));
    }
    std::vector<Field> out;
    auto add = [&](const Field& f) {
      if (const Field* previous = find(out, f.key))
        fail(f.key_node, "duplicate key '" + f.key + "' (first at " + place(at(previous->key_node)) + ")");
      out.push_back(f);
    };
    std::optional<YAML::Node> world_key;
    for (const YAML::Node& map : maps) {
      for (const Field& f : fields_of(map)) {
        if (f.key != "WORLD") {
          add(f);
          continue;
        }
        if (!world_key) world_key = f.key_node;
        if (f.value.IsMap()) {
          for (const Field& inner : fields_of(f.value)) add(inner);
        } else if (!f.value.IsNull()) {
          fail(f.value, "WORLD: expected a mapping (or nothing, with BEHAVIORS and AGENTS beside it), got " +
                            kind_of(f.value));
        }
      }
    }
    for (const auto& [required, meaning] : {std::pair{"BEHAVIORS", "the list of behaviours"}, std::pair{"AGENTS", "the list of agents"}})
      if (!find(out, required)) {
        const YAML::Node where = world_key ? *world_key : maps.empty() ? root : maps.front();
        fail(where, std::string("WORLD: missing ") + required + " (" + meaning + ")" + misspelt(out, required));
      }
    return out;
  }

  void read_settings(const std::vector<Field>& fields) {
    if (const Field* f = find(fields, "TIME_STEP")) {
      world_.time_step = number(f->value, "TIME_STEP");
      if (!(world_.time_step > 0) || !std::isfinite(world_.time_step))
        fail(f->value, "TIME_STEP: expected a positive number of seconds, got " + f->value.Scalar());
    }
    if (const Field* f = find(fields, "INTEGRATOR"))
      world_.integrator = choice(f->value, "INTEGRATOR", "integrator", {"euler", "rk4"}) == "rk4" ? Integrator::rk4 : Integrator::euler;
    if (const Field* f = find(fields, "PROCESS")) default_process_ = choice(f->value, "PROCESS", "mode", {"thread", "process"}) == "process";
    if (const Field* f = find(fields, "ON_AGENT_FAILURE"))
      world_.on_agent_failure = choice(f->value, "ON_AGENT_FAILURE", "policy", {"stop", "freeze"});
    if (const Field* f = find(fields, "SEED")) {
      const std::string text = scalar(f->value, "SEED");
      std::uint64_t seed = 0;
      auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), seed);
      if (text.empty() || ec != std::errc() || ptr != text.data() + text.size())
        fail(f->value, "SEED: expected a non-negative whole number, got '" + text + "'");
      world_.seed = seed;
    }
    if (overrides_.seed) world_.seed = *overrides_.seed;
    if (const Field* f = find(fields, "DURATION")) {
      const double d = number(f->value, "DURATION");
      if (!(d > 0) || !std::isfinite(d)) fail(f->value, "DURATION: expected a positive number of seconds, got " + f->value.Scalar());
      world_.duration = d;
    }
    world_.control_every = steps_of(fields, "CONTROL_PERIOD", 1);
    world_.record_every = steps_of(fields, "RECORD_PERIOD", world_.control_every);
    if (const Field* f = find(fields, "STATE_TIMEOUT")) {
      const double d = number(f->value, "STATE_TIMEOUT");
      if (!(d > 0) || !std::isfinite(d)) fail(f->value, "STATE_TIMEOUT: expected a positive number of seconds, got " + f->value.Scalar());
      world_.state_timeout = d;
    }
    if (const Field* f = find(fields, "COLLISION_DISTANCE")) {
      const double d = number(f->value, "COLLISION_DISTANCE");
      if (!(d > 0) || !std::isfinite(d)) fail(f->value, "COLLISION_DISTANCE: expected a positive distance in metres, got " + f->value.Scalar());
      world_.collision_distance = d;
    }
  }

  // One of a few names, with a "did you mean" for a near miss.
  std::string choice(const YAML::Node& n, const std::string& key, const std::string& what,
                     const std::vector<std::string>& options) const {
    const std::string name = scalar(n, key);
    if (std::find(options.begin(), options.end(), name) == options.end())
      fail(n, key + ": unknown " + what + " '" + name + "' (expected " + join(options, " or ") + ")" + suggestion(name, options));
    return name;
  }

  // A period in seconds as a whole number of time steps.
  std::uint64_t steps_of(const std::vector<Field>& fields, const char* key, std::uint64_t fallback) const {
    const Field* f = find(fields, key);
    if (!f) return fallback;
    const double period = number(f->value, key);
    if (!(period > 0) || !std::isfinite(period))
      fail(f->value, std::string(key) + ": expected a positive number of seconds, got " + f->value.Scalar());
    const double ratio = period / world_.time_step;
    const double steps = std::round(ratio);
    if (steps < 1 || std::abs(ratio - steps) > 1e-9 * std::max(1.0, ratio))
      fail(f->value, std::string(key) + ": expected a whole multiple of TIME_STEP (" + Value::format_number(world_.time_step) +
                         " s), got " + f->value.Scalar() + " s (" + Value::format_number(ratio) + " time steps)");
    if (steps > 1e15) fail(f->value, std::string(key) + ": " + f->value.Scalar() + " s is too long (more than 1e15 time steps)");
    return static_cast<std::uint64_t>(steps);
  }

  void read_world_variables(const std::vector<Field>& fields) {
    Value::Map variables;
    for (const Field& f : fields) {
      if (std::find(world_keys.begin(), world_keys.end(), f.key) != world_keys.end()) continue;
      for (const auto& [name, meaning] : reserved_names)
        if (f.key == name) fail(f.key_node, "world variable '" + name + "': the name is taken by " + meaning + "; choose another name");
      const std::string hint = suggestion(f.key, world_keys);
      if (!hint.empty()) warn(f.key_node, "unknown key '" + f.key + "' taken as a world variable" + hint);
      Value value = to_value(f.value, world_.constants, nullptr);
      if (value.is_number() && is_identifier(f.key)) world_.constants.emplace_back(f.key, value.as_number());
      else if (f.value.IsScalar() && looks_like_expression(f.value.Scalar())) warn_not_a_number(f);
      variables.push_back({f.key, std::move(value)});
    }
    world_.world = Parameters(Value(std::move(variables), {}), "WORLD");
  }
  // Text with arithmetic in it, or a function call: meant as an expression, not as a string.
  static bool looks_like_expression(const std::string& text) {
    if (text.find_first_of("*/^+") != std::string::npos) return true;
    for (std::size_t k = 1; k < text.size(); ++k)
      if (text[k] == '(' && (std::isalnum(static_cast<unsigned char>(text[k - 1])) || text[k - 1] == '_')) return true;
    return false;
  }
  void warn_not_a_number(const Field& f) {
    const std::string& text = f.value.Scalar();
    try {
      evaluator_.evaluate(text, world_.constants, nullptr);
    } catch (const ExpressionError& e) {
      world_.warnings.push_back(locate(f.value, e.position()).str() + ": warning: world variable '" + f.key + "' ('" + text +
                                "') is not a number and is kept as text: " +
                                explain(e, text, known_names(world_.constants, nullptr),
                                        world_.constants.empty() ? "no world variables are defined above it"
                                                                 : "world variables defined above it: " + join(world_variable_names())));
    }
  }

  // ---- behaviours -------------------------------------------------------------------------
  void read_behaviors(const std::vector<Field>& fields) {
    const YAML::Node list = find(fields, "BEHAVIORS")->value;
    if (!list.IsSequence())
      fail(list, "BEHAVIORS: expected a list of behaviours (each starting with '- name: <name>'), got " + kind_of(list));
    if (list.size() == 0) fail(list, "BEHAVIORS: expected at least one behaviour, got an empty list");
    const Field* map_field = find(fields, "DYNAMIC_MAP");
    if (map_field && !map_field->value.IsSequence())
      fail(map_field->value, "DYNAMIC_MAP: expected a list with one entry per behaviour, in the order of BEHAVIORS, got " +
                                 kind_of(map_field->value));
    if (map_field && map_field->value.size() > list.size())
      fail(map_field->value[list.size()], "DYNAMIC_MAP: entry " + std::to_string(list.size() + 1) + " has no behaviour: BEHAVIORS lists " +
                                              std::to_string(list.size()) + " (entry k gives the dynamics of behaviour k)");

    for (std::size_t k = 0; k < list.size(); ++k) {
      const YAML::Node item = list[k];
      if (!item.IsMap()) fail(item, "behaviour: expected a mapping with name, states and control_commands, got " + kind_of(item));
      const std::vector<Field> bf = fields_of(item);
      BehaviorConfig b;
      b.where = at(item);
      for (const Field& f : bf)
        if (std::find(behavior_keys.begin(), behavior_keys.end(), f.key) == behavior_keys.end())
          warn(f.key_node, "unknown key '" + f.key + "' in behaviour ignored" + suggestion(f.key, behavior_keys));
      const Field* name = find(bf, "name");
      if (!name) fail(item, "behaviour: missing 'name'" + misspelt(bf, "name"));
      b.name = scalar(name->value, "behaviour name");
      if (b.name.empty()) fail(name->value, "behaviour name: expected a name, got an empty text");
      for (const BehaviorConfig& other : world_.behaviors)
        if (other.name == b.name) fail(name->value, "duplicate behaviour '" + b.name + "' (first at " + place(other.where) + ")");
      const Field* states = find(bf, "states");
      if (!states) fail(item, "behaviour '" + b.name + "': missing 'states' (a list of state names like [x, y])" + misspelt(bf, "states"));
      b.states = names(states->value, "states of behaviour '" + b.name + "'");
      if (b.states.empty()) fail(states->value, "behaviour '" + b.name + "': expected at least one state, got an empty list");
      const Field* commands = find(bf, "control_commands");
      if (commands) b.commands = names(commands->value, "control_commands of behaviour '" + b.name + "'");
      check_names(b, states->value, commands ? commands->value : YAML::Node());

      const Field* inner_map = find(bf, "DYNAMIC_MAP");
      const Field* plugin = find(bf, "dynamics");
      std::optional<YAML::Node> equations;
      if (inner_map) equations = inner_map->value;
      if (map_field && k < map_field->value.size() && !map_field->value[k].IsNull()) {
        if (inner_map)
          fail(map_field->value[k], "behaviour '" + b.name + "' has a DYNAMIC_MAP inside it (at " + place(at(inner_map->key_node)) +
                                        ") and another here in the world's DYNAMIC_MAP");
        equations = map_field->value[k];
      }
      if (plugin && equations)
        fail(plugin->value, "behaviour '" + b.name + "': expected either a DYNAMIC_MAP (at " + place(at(*equations)) +
                                ") or a dynamics plugin, not both");
      if (plugin) {
        b.dynamics_plugin = scalar(plugin->value, "dynamics");
        if (b.dynamics_plugin.empty()) fail(plugin->value, "dynamics: expected a plugin name or a path to a .so, got an empty text");
        b.dynamics_where = text_at(plugin->value);
      } else if (equations) {
        read_equations(b, *equations);
      } else {
        fail(item, "behaviour '" + b.name +
                       "' has no dynamics: expected a DYNAMIC_MAP (state: 'expression' for each state) or 'dynamics: <plugin>'" +
                       misspelt(bf, "DYNAMIC_MAP") + misspelt(bf, "dynamics"));
      }
      world_.behaviors.push_back(std::move(b));
    }
  }

  // States and commands are variables of the dynamics: their names must be free there.
  void check_names(const BehaviorConfig& b, const YAML::Node& states, const YAML::Node& commands) const {
    const auto check = [&](const std::string& name, const YAML::Node& where, const char* kind) {
      for (const char* reserved : {"t", "pi"})
        if (name == reserved)
          for (const auto& [word, meaning] : reserved_names)
            if (word == name) fail(where, "behaviour '" + b.name + "': '" + name + "' is " + meaning + " and cannot be a " + kind);
      if (const Value* v = world_.world.find(name); v && v->is_number())
        fail(where, "behaviour '" + b.name + "': " + kind + " '" + name + "' has the name of the world variable at " + place(v->where()) +
                        "; rename one of them");
    };
    for (std::size_t k = 0; k < b.states.size(); ++k) check(b.states[k], states[k], "state");
    for (std::size_t k = 0; k < b.commands.size(); ++k) {
      if (std::find(b.states.begin(), b.states.end(), b.commands[k]) != b.states.end())
        fail(commands[k], "behaviour '" + b.name + "': '" + b.commands[k] + "' is both a state and a control command");
      check(b.commands[k], commands[k], "control command");
    }
  }

  void read_equations(BehaviorConfig& b, const YAML::Node& node) {
    const YAML::Node map = as_mapping(node, "DYNAMIC_MAP of behaviour '" + b.name + "'");
    b.equations.assign(b.states.size(), {});
    b.equation_where.assign(b.states.size(), {});
    std::vector<std::string> variables = b.states;
    variables.insert(variables.end(), b.commands.begin(), b.commands.end());
    variables.push_back("t");
    std::vector<std::string> known = variables;
    for (const std::string& name : world_variable_names()) known.push_back(name);
    for (const std::string& name : builtin_constants) known.push_back(name);
    std::vector<std::string> parts = {(b.states.size() == 1 ? "the state " : "the states ") + join(b.states)};
    if (!b.commands.empty()) parts.push_back((b.commands.size() == 1 ? "the control command " : "the control commands ") + join(b.commands));
    parts.push_back("the time t");
    if (!world_.constants.empty())
      parts.push_back((world_.constants.size() == 1 ? "the world variable " : "the world variables ") + join(world_variable_names()));
    std::string usable = "the dynamics may use " + parts.front();
    for (std::size_t k = 1; k < parts.size(); ++k) usable += (k + 1 == parts.size() ? " and " : ", ") + parts[k];
    for (const Field& f : fields_of(map)) {
      const auto state = std::find(b.states.begin(), b.states.end(), f.key);
      if (state == b.states.end())
        fail(f.key_node, "DYNAMIC_MAP: '" + f.key + "' is not a state of behaviour '" + b.name + "' (states: " + join(b.states) + ")" +
                             suggestion(f.key, b.states));
      const std::size_t k = static_cast<std::size_t>(state - b.states.begin());
      const std::string& text = b.equations[k] = scalar(f.value, "DYNAMIC_MAP '" + f.key + "'");
      b.equation_where[k] = text_at(f.value);
      const std::string what = "behaviour '" + b.name + "', dynamic of '" + f.key + "' ('" + text + "'): ";
      try {
        check_expression(text, variables, world_.constants);
      } catch (const ExpressionError& e) {
        throw ConfigError(locate(f.value, error_position(e, text)), what + explain(e, text, known, usable));
      }
      // muparser would assign to the variable: a typo for == at best.
      for (std::size_t c = 0; c < text.size(); ++c)
        if (text[c] == '=' && (c + 1 >= text.size() || text[c + 1] != '=') && (c == 0 || std::string_view("=<>!").find(text[c - 1]) == std::string_view::npos))
          throw ConfigError(locate(f.value, static_cast<int>(c)), what + "'=' would assign; a dynamic is an expression of the derivative (compare with ==)");
    }
    for (std::size_t k = 0; k < b.states.size(); ++k)
      if (b.equations[k].empty())
        fail(map, "DYNAMIC_MAP of behaviour '" + b.name + "': state '" + b.states[k] + "' has no dynamic (expected " + b.states[k] +
                      ": 'expression')");
  }

  // OBSTACLES: a list of {polygon: [[x, y], ...]} (three points or more) and {wall: [[x, y], ...]}
  // (two or more: a chain of segments), numbers or expressions of the world variables.
  void read_obstacles(const std::vector<Field>& fields) {
    const Field* f = find(fields, "OBSTACLES");
    if (!f) return;
    if (!f->value.IsSequence())
      fail(f->value, "OBSTACLES: expected a list of {polygon: [[x, y], ...]} and {wall: [[x, y], ...]}, got " + kind_of(f->value));
    for (const YAML::Node& item : f->value) {
      const std::vector<Field> of = item.IsMap() ? fields_of(item) : std::vector<Field>{};
      if (of.size() != 1 || (of[0].key != "polygon" && of[0].key != "wall"))
        fail(item, "OBSTACLES: expected {polygon: [[x, y], ...]} or {wall: [[x, y], ...]}, got " + kind_of(item));
      Obstacle o;
      o.closed = of[0].key == "polygon";
      const YAML::Node& list = of[0].value;
      if (!list.IsSequence()) fail(list, "OBSTACLES " + of[0].key + ": expected a list of points [x, y], got " + kind_of(list));
      for (const YAML::Node& point : list) {
        if (!point.IsSequence() || point.size() != 2) fail(point, "OBSTACLES " + of[0].key + ": expected a point [x, y], got " + kind_of(point));
        const Point xy{number(point[0], "OBSTACLES x"), number(point[1], "OBSTACLES y")};
        if (!std::isfinite(xy.x) || !std::isfinite(xy.y)) fail(point, "OBSTACLES " + of[0].key + ": a point must be finite");
        o.points.push_back(xy);
      }
      const std::size_t least = o.closed ? 3 : 2;
      if (o.points.size() < least)
        fail(list, "OBSTACLES " + of[0].key + ": expected at least " + std::to_string(least) + " points, got " + std::to_string(o.points.size()));
      world_.obstacles.push_back(std::move(o));
    }
  }

  // ---- agents -----------------------------------------------------------------------------
  // COMMUNICATION: one chain for every topic, or a map from topic names (and `default`, the
  // chain of the topics not named) to chains.
  void read_communication(const std::vector<Field>& fields) {
    const Field* f = find(fields, "COMMUNICATION");
    if (!f || !f->value.IsMap()) {
      world_.communication = read_plugin_list(fields, "COMMUNICATION", "channel stage", "channel");
      return;
    }
    for (const Field& topic : fields_of(f->value)) {
      if (topic.key.empty()) fail(topic.key_node, "COMMUNICATION: expected a topic name or 'default', got an empty text");
      const std::string key = "COMMUNICATION: " + topic.key;
      std::vector<ChannelStageConfig> chain = read_plugin_list(topic.value, key, "channel stage", "channel");
      if (topic.key == "default") {
        world_.communication = std::move(chain);
      } else {
        world_.topic_communication.push_back({topic.key, at(topic.key_node), std::move(chain)});
      }
    }
  }
  void read_world_plugins(const std::vector<Field>& fields) {
    world_.world_plugins = read_plugin_list(fields, "WORLD_PLUGINS", "world plugin", "world plugin");
    for (const ChannelStageConfig& w : world_.world_plugins) {
      // A plugin given by its path is named by its file: "plugins/tasks.so" sends as "world/tasks".
      const std::string name = "world/" + std::filesystem::path(w.plugin).stem().string();
      if (std::find(world_.sender_names.begin(), world_.sender_names.end(), name) != world_.sender_names.end())
        throw ConfigError(w.where, "WORLD_PLUGINS: '" + w.plugin + "' twice: each world plugin's messages come from '" + name +
                                       "', which must be unique");
      world_.sender_names.push_back(name);
    }
  }

  // A list of `- plugin: NAME` entries with the plugin's parameters.
  std::vector<ChannelStageConfig> read_plugin_list(const std::vector<Field>& fields, const char* key, const char* item_kind,
                                                   const std::string& owner) {
    const Field* f = find(fields, key);
    if (!f) return {};
    return read_plugin_list(f->value, key, item_kind, owner);
  }
  std::vector<ChannelStageConfig> read_plugin_list(const YAML::Node& list, const std::string& k, const char* item_kind,
                                                   const std::string& owner) {
    std::vector<ChannelStageConfig> out;
    const bool stage_names = owner == "channel";  // only a channel stage may be given a `name`
    if (!list.IsSequence())
      fail(list, k + ": expected a list of " + item_kind + "s (- plugin: NAME, then its parameters), got " + kind_of(list));
    for (const YAML::Node& item : list) {
      if (!item.IsMap()) fail(item, k + ": expected a " + item_kind + " (plugin: NAME and its parameters), got " + kind_of(item));
      const std::vector<Field> sf = fields_of(item);
      const Field* plugin = find(sf, "plugin");
      if (!plugin) fail(item, k + ": a " + item_kind + " without 'plugin' (the plugin's name)" + misspelt(sf, "plugin"));
      ChannelStageConfig stage;
      stage.plugin = scalar(plugin->value, "plugin");
      if (stage.plugin.empty()) fail(plugin->value, "plugin: expected a " + owner + " plugin name or a path to a .so, got an empty text");
      stage.where = text_at(plugin->value);
      const Field* name = stage_names ? find(sf, "name") : nullptr;
      if (name) {
        stage.name = scalar(name->value, "name");
        if (!is_identifier(stage.name))
          fail(name->value, "name: '" + stage.name + "' is not a valid name (letters, digits, _; not starting with a digit)");
        for (const ChannelStageConfig& other : out)
          if (other.name == stage.name)
            fail(name->value, "name: '" + stage.name + "' is already the name of another stage of " + k + " (at " + place(other.where) + ")");
      }
      Value::Map parameters;
      for (const Field& p : sf) {
        if (p.key == "plugin" || &p == name) continue;
        stage.keys.emplace_back(p.key, at(p.key_node));
        parameters.push_back({p.key, to_value(p.value, world_.constants, nullptr)});
      }
      stage.parameters = Parameters(Value(std::move(parameters), at(item).str()), owner + " '" + stage.plugin + "'");
      out.push_back(std::move(stage));
    }
    return out;
  }

  void read_agents(const std::vector<Field>& fields) {
    const YAML::Node list = find(fields, "AGENTS")->value;
    if (!list.IsSequence())
      fail(list, "AGENTS: expected a list of agents (each starting with '- agent: <name>'), got " + kind_of(list));
    for (const YAML::Node& item : list) {
      if (!item.IsMap()) fail(item, "agent: expected a mapping with agent, BEHAVIOR and INITIAL, got " + kind_of(item));
      read_agent_entry(item);
    }
    if (world_.agents.empty()) fail(list, "AGENTS: expected at least one agent, got an empty list");
  }

  static bool is_agent_key(const std::string& key) {
    return std::find(agent_keys.begin(), agent_keys.end(), key) != agent_keys.end();
  }

  void read_agent_entry(const YAML::Node& item) {
    const std::vector<Field> af = fields_of(item);
    const Field* name = find(af, "agent");
    if (!name) fail(item, "agent: missing 'agent' (the agent's name)" + misspelt(af, "agent"));
    const std::string base = scalar(name->value, "agent name");
    if (base.empty()) fail(name->value, "agent name: expected a name, got an empty text");
    for (char c : base)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.')
        fail(name->value, "agent name '" + base + "': expected letters, digits, '_', '-' and '.' only");
    for (const Field& f : af)
      if (!is_agent_key(f.key)) {
        const std::string hint = suggestion(f.key, agent_keys);
        if (!hint.empty()) warn(f.key_node, "unknown key '" + f.key + "' taken as a parameter of agent '" + base + "'" + hint);
      }

    std::size_t count = 1;
    const Field* count_field = find(af, "COUNT");
    if (count_field) {
      const double n = number(count_field->value, "COUNT");
      if (n < 1 || n != std::floor(n) || n > 1e7) {
        const std::string& text = count_field->value.Scalar();
        const std::string value = Value::format_number(n);
        fail(count_field->value, "COUNT: expected a whole number from 1 to 10000000, got " + (text == value ? text : "'" + text + "' = " + value));
      }
      count = static_cast<std::size_t>(n);
    }
    const Field* behavior = find(af, "BEHAVIOR");
    std::vector<std::string> behavior_names;
    for (const BehaviorConfig& b : world_.behaviors) behavior_names.push_back(b.name);
    if (!behavior)
      fail(item, "agent '" + base + "': missing BEHAVIOR (one of: " + join(behavior_names) + ")" + misspelt(af, "BEHAVIOR"));
    const std::string behavior_name = scalar(behavior->value, "BEHAVIOR");
    const auto b = std::find(behavior_names.begin(), behavior_names.end(), behavior_name);
    if (b == behavior_names.end())
      fail(behavior->value, "agent '" + base + "': unknown behaviour '" + behavior_name + "' (defined: " + join(behavior_names) + ")" +
                                suggestion(behavior_name, behavior_names));

    for (std::size_t i = 0; i < count; ++i) {
      AgentConfig agent;
      agent.name = count_field ? base + "_" + std::to_string(i) : base;
      agent.behavior = static_cast<std::size_t>(b - behavior_names.begin());
      agent.where = at(item);
      agent.seed = derive_seed(world_.seed, "agent/" + agent.name);
      if (const auto [other, added] = agent_places_.emplace(agent.name, agent.where); !added)
        fail(name->value, "duplicate agent name '" + agent.name + "'" +
                              (count_field ? " (made by COUNT from '" + base + "')" : std::string()) + ": the agent at " +
                              place(other->second) + " has it already");
      RandomStream random(derive_seed(world_.seed, "config/" + agent.name));
      NamedValues index{{"i", static_cast<double>(i)}};
      read_initial(agent, af, item, index, random);
      read_agent_options(agent, af, index);
      Value::Map parameters;
      NamedValues names = world_.constants;
      names.insert(names.end(), index.begin(), index.end());
      for (const Field& f : af)
        if (!is_agent_key(f.key)) parameters.push_back({f.key, to_value(f.value, names, &random)});
      agent.parameters = Parameters(Value(std::move(parameters), at(item).str()), "agent '" + agent.name + "'");
      world_.agent_names.push_back(agent.name);
      world_.agents.push_back(std::move(agent));
    }
  }

  void read_initial(AgentConfig& agent, const std::vector<Field>& af, const YAML::Node& item, const NamedValues& index,
                    RandomStream& random) const {
    const BehaviorConfig& b = world_.behaviors[agent.behavior];
    const Field* initial = find(af, "INITIAL");
    if (!initial)
      fail(item, "agent '" + agent.name + "': missing INITIAL (a value for each of: " + join(b.states) + ")" + misspelt(af, "INITIAL"));
    const YAML::Node map = as_mapping(initial->value, "INITIAL of agent '" + agent.name + "'");
    agent.initial.assign(b.states.size(), 0.0);
    std::vector<bool> given(b.states.size(), false);
    // Earlier states may appear in later ones' expressions, e.g. theta: 'atan2(-y, -x)'.
    NamedValues names = index;
    for (const Field& f : fields_of(map)) {
      const auto state = std::find(b.states.begin(), b.states.end(), f.key);
      if (state == b.states.end())
        fail(f.key_node, "INITIAL of agent '" + agent.name + "': '" + f.key + "' is not a state of behaviour '" + b.name +
                             "' (states: " + join(b.states) + ")" + suggestion(f.key, b.states));
      const std::size_t k = static_cast<std::size_t>(state - b.states.begin());
      Notes later;
      for (std::size_t j = 0; j < b.states.size(); ++j)
        if (!given[j])
          later.emplace_back(b.states[j], "'" + b.states[j] + (j == k ? "' is the state being given" : "' is a state given after this one") +
                                              ": an INITIAL value may use only the states given before it");
      const std::string what = "INITIAL '" + f.key + "' of agent '" + agent.name + "'";
      agent.initial[k] = number(f.value, what, names, &random, later);
      if (!std::isfinite(agent.initial[k]))
        fail(f.value, what + ": expected a finite number, got " + Value::format_number(agent.initial[k]) + " from '" + f.value.Scalar() + "'");
      given[k] = true;
      names.emplace_back(f.key, agent.initial[k]);
    }
    for (std::size_t k = 0; k < b.states.size(); ++k)
      if (!given[k])
        fail(map, "INITIAL of agent '" + agent.name + "': missing state '" + b.states[k] + "' (behaviour '" + b.name + "' has states " +
                      join(b.states) + ")");
  }

  void read_agent_options(AgentConfig& agent, const std::vector<Field>& af, const NamedValues& index) const {
    if (const Field* f = find(af, "SIMULATED")) {
      const std::string text = scalar(f->value, "SIMULATED");
      if (text == "1" || text == "true" || text == "yes") agent.simulated = true;
      else if (text == "0" || text == "false" || text == "no") agent.simulated = false;
      else fail(f->value, "SIMULATED: expected 1 (simulated) or 0 (a real robot), got '" + text + "'");
    }
    if (const Field* f = find(af, "ADDRESS")) {
      if (agent.simulated) fail(f->key_node, "ADDRESS of agent '" + agent.name + "': only a real agent (SIMULATED: 0) has an address");
      agent.address = scalar(f->value, "ADDRESS");
      agent.address_where = text_at(f->value);
      if (!parse_endpoint(agent.address))
        fail(f->value, "ADDRESS of agent '" + agent.name + "': expected HOST:PORT (a UDP port 1-65535), got '" +
                           agent.address + "'");
    }
    if (const Field* f = find(af, "ROBOT")) {
      if (agent.simulated) fail(f->key_node, "ROBOT of agent '" + agent.name + "': only a real agent (SIMULATED: 0) drives a robot");
      if (!f->value.IsMap()) fail(f->value, "ROBOT of agent '" + agent.name + "': expected a map such as {serial: /dev/ttyACM0, baud: 115200}");
      std::vector<Value::Entry> entries;
      for (const Field& r : fields_of(f->value)) entries.push_back({r.key, to_value(r.value, world_.constants, nullptr)});
      agent.robot = Parameters(Value(std::move(entries), at(f->value).str()), "ROBOT of agent '" + agent.name + "'");
    }
    agent.process = default_process_;
    if (const Field* f = find(af, "PROCESS")) agent.process = choice(f->value, "PROCESS", "mode", {"thread", "process"}) == "process";
    if (const Field* f = find(af, "CONTROLLER")) {
      agent.controller = scalar(f->value, "CONTROLLER");
      if (agent.controller.empty())
        fail(f->value, "CONTROLLER: expected a control-law plugin name or a path to a .so, got an empty text");
      agent.controller_where = text_at(f->value);
    }
    if (const Field* f = find(af, "COMMUNICATION_AREA")) agent.area = communication_area(f->value, index);
  }

  CommunicationArea communication_area(const YAML::Node& n, const NamedValues& index) const {
    const std::string text = scalar(n, "COMMUNICATION_AREA");
    CommunicationArea area{0.0, text};
    const std::string prefix = "circle(";
    if (!text.starts_with(prefix) || !text.ends_with(")"))
      fail(n, "COMMUNICATION_AREA: expected circle(R) with R the radius in metres, got '" + text + "'");
    const std::string radius = text.substr(prefix.size(), text.size() - prefix.size() - 1);
    NamedValues names = world_.constants;
    names.insert(names.end(), index.begin(), index.end());
    try {
      area.radius = evaluator_.evaluate(radius, names, nullptr);
    } catch (const ExpressionError& e) {
      throw ConfigError(locate(n, static_cast<int>(prefix.size()) + e.position()),
                        "COMMUNICATION_AREA: expected circle(R) with R a number or an expression, got '" + text +
                            "': " + explain(e, radius, known_names(names, nullptr), defined_text(names)));
    }
    if (!(area.radius >= 0))
      throw ConfigError(locate(n, static_cast<int>(prefix.size())), "COMMUNICATION_AREA: expected a radius >= 0, got " +
                                                                        Value::format_number(area.radius) + " from '" + text + "'");
    return area;
  }

  std::string file_;
  LoadOverrides overrides_;
  WorldConfig world_;
  mutable ExpressionEvaluator evaluator_;  // evaluating changes nothing the loader shows
  bool default_process_ = false;  // the world's PROCESS
  std::vector<std::string> lines_;  // the source, for columns inside scalars
  mutable std::map<int, SourceLocation> empty_value_key_;  // empty values by their mark: their key's place
  std::unordered_map<std::string, SourceLocation> agent_places_;  // every agent name so far: where it was given
};

}  // namespace

std::size_t WorldConfig::linked_chain_index() const {
  if (!communication.empty()) return 0;
  for (std::size_t k = 0; k < topic_communication.size(); ++k)
    if (!topic_communication[k].stages.empty()) return k + 1;
  return 0;
}

const std::vector<ChannelStageConfig>& WorldConfig::linked_chain() const {
  const std::size_t c = linked_chain_index();
  return c == 0 ? communication : topic_communication[c - 1].stages;
}

std::uint64_t WorldConfig::steps_for(double seconds) const {
  return static_cast<std::uint64_t>(std::llround(seconds / time_step));
}

// A real agent (SIMULATED: 0) is never one of them: its process runs in real time and reports
// its state, it is not stepped in lockstep.
std::vector<bool> process_agents(const WorldConfig& world, const std::string& override_list) {
  std::vector<bool> remote;
  for (const AgentConfig& a : world.agents) remote.push_back(a.simulated && (override_list == "all" || (a.process && override_list.empty())));
  if (override_list.empty() || override_list == "none" || override_list == "all") return remote;
  for (const std::string& name : split_list(override_list, ',')) {
    const auto a = std::find_if(world.agents.begin(), world.agents.end(), [&](const AgentConfig& c) { return c.name == name; });
    if (a == world.agents.end()) throw std::invalid_argument("no agent '" + name + "' in " + world.file);
    if (!a->simulated)
      throw std::invalid_argument("agent '" + name + "' is a real agent (SIMULATED: 0): its own process reports its state, it does not run in lockstep");
    remote[static_cast<std::size_t>(a - world.agents.begin())] = true;
  }
  return remote;
}

std::vector<std::string> WorldConfig::all_state_names() const {
  std::vector<std::string> out;
  for (const AgentConfig& a : agents)
    for (const std::string& s : behaviors[a.behavior].states)
      if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
  return out;
}

WorldConfig parse_world(const std::string& yaml_text, const std::string& file_label, const std::filesystem::path& directory,
                        const LoadOverrides& overrides) {
  return Loader(file_label, directory, overrides).load(yaml_text);
}

WorldConfig load_world_file(const std::filesystem::path& file, const LoadOverrides& overrides) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError({file.string(), 0, 0}, "cannot open the config file");
  std::ostringstream text;
  text << in.rdbuf();
  std::filesystem::path directory = std::filesystem::absolute(file).parent_path();
  return parse_world(text.str(), file.string(), directory, overrides);
}

}  // namespace ascari

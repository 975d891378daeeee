// Reads a world config (yaml-cpp) into a WorldConfig, with a file:line:column error for
// everything that is wrong. Accepts the paper's printed layout (a list whose item holds
// `WORLD:` with empty value beside BEHAVIORS, DYNAMIC_MAP and AGENTS) and the nested one
// (`WORLD:` a mapping holding them).
#include "random.hpp"
#include "world.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace ascari {

namespace {

const std::vector<std::string> world_keys = {"BEHAVIORS",      "DYNAMIC_MAP",   "AGENTS", "TIME_STEP", "INTEGRATOR", "SEED",
                                             "DURATION",       "CONTROL_PERIOD", "RECORD_PERIOD"};
const std::vector<std::string> behavior_keys = {"name", "states", "control_commands", "DYNAMIC_MAP", "dynamics"};
const std::vector<std::string> agent_keys = {"agent",     "BEHAVIOR",   "INITIAL", "COMMUNICATION_AREA",
                                             "SIMULATED", "CONTROLLER", "COUNT"};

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
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw ConfigError(at(e.mark), "invalid YAML: " + e.msg);
    }
    const std::vector<Field> fields = world_fields(root);
    read_settings(fields);
    read_world_variables(fields);
    read_behaviors(fields);
    read_agents(fields);
    return std::move(world_);
  }

private:
  // ---- locations and messages ------------------------------------------------------------
  SourceLocation at(const YAML::Mark& m) const {
    if (m.is_null()) return {file_, 0, 0};
    return {file_, m.line + 1, m.column + 1};
  }
  SourceLocation at(const YAML::Node& n) const { return at(n.Mark()); }
  // Where the text of a scalar starts (after its opening quote, if quoted).
  SourceLocation text_at(const YAML::Node& n) const { return at(n).shifted(n.Tag() == "!" ? 1 : 0); }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& message) const { throw ConfigError(at(n), message); }
  void warn(const YAML::Node& n, const std::string& message) { world_.warnings.push_back(at(n).str() + ": warning: " + message); }

  static std::string suggestion(const std::string& word, const std::vector<std::string>& candidates) {
    const std::string best = closest_match(word, candidates);
    return best.empty() || best == word ? "" : "; did you mean '" + best + "'?";
  }
  static std::string join(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
  }
  static const char* kind_of(const YAML::Node& n) {
    switch (n.Type()) {
      case YAML::NodeType::Null: return "nothing";
      case YAML::NodeType::Scalar: return "a scalar";
      case YAML::NodeType::Sequence: return "a list";
      case YAML::NodeType::Map: return "a mapping";
      default: return "an undefined value";
    }
  }

  // ---- typed reads ------------------------------------------------------------------------
  std::string scalar(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + ": expected a scalar, got " + kind_of(n));
    return n.Scalar();
  }
  // A number, or an expression over the numeric world variables (and `extra`).
  double number(const YAML::Node& n, const std::string& what, const NamedValues& extra = {},
                RandomStream* random = nullptr) const {
    const std::string text = scalar(n, what);
    if (std::optional<double> x = plain_number(text)) return *x;
    NamedValues names = world_.constants;
    names.insert(names.end(), extra.begin(), extra.end());
    try {
      return evaluate_expression(text, names, random);
    } catch (const ExpressionError& e) {
      throw ConfigError(text_at(n).shifted(e.position()), what + ": expected a number or expression, got '" + text + "': " + e.what());
    }
  }
  static std::optional<double> plain_number(const std::string& text) {
    double x = 0;
    const char* end = text.data() + text.size();
    const char* begin = text.data() + (text.starts_with('+') ? 1 : 0);
    auto [ptr, ec] = std::from_chars(begin, end, x);
    if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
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
        if (f.key == key) fail(it->first, "duplicate key '" + key + "' (first at " + at(f.key_node).str() + ")");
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
            s.number = evaluate_expression(s.text, names, random);
            s.has_number = true;
          } catch (const ExpressionError& e) {
            s.number_error = e.what();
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
        if (!item.IsMap()) fail(item, "expected a mapping with WORLD, BEHAVIORS and AGENTS, got " + std::string(kind_of(item)));
        maps.push_back(item);
      }
    } else {
      throw ConfigError({file_, 1, 1}, "expected a WORLD with BEHAVIORS and AGENTS, got " + std::string(kind_of(root)));
    }
    std::vector<Field> out;
    auto add = [&](const Field& f) {
      if (const Field* previous = find(out, f.key))
        fail(f.key_node, "duplicate key '" + f.key + "' (first at " + at(previous->key_node).str() + ")");
      out.push_back(f);
    };
    for (const YAML::Node& map : maps) {
      for (const Field& f : fields_of(map)) {
        if (f.key != "WORLD") {
          add(f);
        } else if (f.value.IsMap()) {
          for (const Field& inner : fields_of(f.value)) add(inner);
        } else if (!f.value.IsNull()) {
          fail(f.value, "WORLD: expected a mapping or nothing, got " + std::string(kind_of(f.value)));
        }
      }
    }
    for (const char* required : {"BEHAVIORS", "AGENTS"})
      if (!find(out, required)) {
        const YAML::Node& first = maps.empty() ? root : maps.front();
        fail(first, std::string("missing ") + required + " in WORLD");
      }
    return out;
  }

  void read_settings(const std::vector<Field>& fields) {
    if (const Field* f = find(fields, "TIME_STEP")) {
      world_.time_step = number(f->value, "TIME_STEP");
      if (!(world_.time_step > 0) || !std::isfinite(world_.time_step))
        fail(f->value, "TIME_STEP: must be a positive number of seconds, got " + f->value.Scalar());
    }
    if (const Field* f = find(fields, "INTEGRATOR")) {
      const std::string name = scalar(f->value, "INTEGRATOR");
      if (name == "euler") world_.integrator = Integrator::euler;
      else if (name == "rk4") world_.integrator = Integrator::rk4;
      else fail(f->value, "INTEGRATOR: unknown integrator '" + name + "' (expected euler or rk4)" + suggestion(name, {"euler", "rk4"}));
    }
    if (const Field* f = find(fields, "SEED")) {
      const std::string text = scalar(f->value, "SEED");
      std::uint64_t seed = 0;
      auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), seed);
      if (ec != std::errc() || ptr != text.data() + text.size()) fail(f->value, "SEED: expected a non-negative whole number, got '" + text + "'");
      world_.seed = seed;
    }
    if (overrides_.seed) world_.seed = *overrides_.seed;
    if (const Field* f = find(fields, "DURATION")) {
      const double d = number(f->value, "DURATION");
      if (!(d > 0) || !std::isfinite(d)) fail(f->value, "DURATION: must be a positive number of seconds");
      world_.duration = d;
    }
    world_.control_every = steps_of(fields, "CONTROL_PERIOD", 1);
    world_.record_every = steps_of(fields, "RECORD_PERIOD", world_.control_every);
  }

  std::uint64_t steps_of(const std::vector<Field>& fields, const char* key, std::uint64_t fallback) const {
    const Field* f = find(fields, key);
    if (!f) return fallback;
    const double period = number(f->value, key);
    const double ratio = period / world_.time_step;
    const double steps = std::round(ratio);
    if (!(period > 0) || steps < 1 || std::abs(ratio - steps) > 1e-9 * std::max(1.0, ratio))
      fail(f->value, std::string(key) + ": must be a whole multiple of TIME_STEP (" + Value::format_number(world_.time_step) +
                         " s), got " + f->value.Scalar());
    return static_cast<std::uint64_t>(steps);
  }

  void read_world_variables(const std::vector<Field>& fields) {
    Value::Map variables;
    for (const Field& f : fields) {
      if (std::find(world_keys.begin(), world_keys.end(), f.key) != world_keys.end()) continue;
      const std::string hint = suggestion(f.key, world_keys);
      if (!hint.empty()) warn(f.key_node, "unknown key '" + f.key + "' taken as a world variable" + hint);
      Value value = to_value(f.value, world_.constants, nullptr);
      if (value.is_number() && is_identifier(f.key)) world_.constants.emplace_back(f.key, value.as_number());
      variables.push_back({f.key, std::move(value)});
    }
    world_.world = Parameters(Value(std::move(variables), {}), "WORLD");
  }

  // ---- behaviours -------------------------------------------------------------------------
  void read_behaviors(const std::vector<Field>& fields) {
    const YAML::Node list = find(fields, "BEHAVIORS")->value;
    if (!list.IsSequence()) fail(list, "BEHAVIORS: expected a list of behaviours, got " + std::string(kind_of(list)));
    const Field* map_field = find(fields, "DYNAMIC_MAP");
    if (map_field && !map_field->value.IsSequence())
      fail(map_field->value, "DYNAMIC_MAP: expected a list aligned with BEHAVIORS, got " + std::string(kind_of(map_field->value)));
    if (map_field && map_field->value.size() > list.size())
      fail(map_field->value[list.size()], "DYNAMIC_MAP: more entries than BEHAVIORS (" + std::to_string(list.size()) + ")");

    for (std::size_t k = 0; k < list.size(); ++k) {
      const YAML::Node item = list[k];
      if (!item.IsMap()) fail(item, "behaviour: expected a mapping with name, states and control_commands");
      const std::vector<Field> bf = fields_of(item);
      BehaviorConfig b;
      b.where = at(item);
      for (const Field& f : bf)
        if (std::find(behavior_keys.begin(), behavior_keys.end(), f.key) == behavior_keys.end())
          warn(f.key_node, "unknown key '" + f.key + "' in behaviour ignored" + suggestion(f.key, behavior_keys));
      const Field* name = find(bf, "name");
      if (!name) fail(item, "behaviour: missing 'name'");
      b.name = scalar(name->value, "behaviour name");
      for (const BehaviorConfig& other : world_.behaviors)
        if (other.name == b.name) fail(name->value, "duplicate behaviour '" + b.name + "' (first at " + other.where.str() + ")");
      const Field* states = find(bf, "states");
      if (!states) fail(item, "behaviour '" + b.name + "': missing 'states'");
      b.states = names(states->value, "states");
      if (b.states.empty()) fail(states->value, "behaviour '" + b.name + "': needs at least one state");
      if (const Field* commands = find(bf, "control_commands")) b.commands = names(commands->value, "control_commands");
      check_names_distinct(b, states->value);

      const Field* inner_map = find(bf, "DYNAMIC_MAP");
      const Field* plugin = find(bf, "dynamics");
      std::optional<YAML::Node> equations;
      if (inner_map) equations = inner_map->value;
      if (map_field && k < map_field->value.size() && !map_field->value[k].IsNull()) {
        if (inner_map) fail(map_field->value[k], "behaviour '" + b.name + "' has a DYNAMIC_MAP inside it and another in the world's DYNAMIC_MAP");
        equations = map_field->value[k];
      }
      if (plugin && equations) fail(plugin->value, "behaviour '" + b.name + "': give either a DYNAMIC_MAP or a dynamics plugin, not both");
      if (plugin) {
        b.dynamics_plugin = scalar(plugin->value, "dynamics");
        b.dynamics_where = text_at(plugin->value);
      } else if (equations) {
        read_equations(b, *equations);
      } else {
        fail(item, "behaviour '" + b.name + "' has no dynamics: give a DYNAMIC_MAP entry (x: 'expression' for each state) or 'dynamics: <plugin>'");
      }
      world_.behaviors.push_back(std::move(b));
    }
  }

  void check_names_distinct(const BehaviorConfig& b, const YAML::Node& where) const {
    for (const std::string& c : b.commands)
      if (std::find(b.states.begin(), b.states.end(), c) != b.states.end())
        fail(where, "behaviour '" + b.name + "': '" + c + "' is both a state and a control command");
    for (const std::string& n : b.states)
      if (n == "t") fail(where, "behaviour '" + b.name + "': 't' is the time and cannot be a state");
  }

  void read_equations(BehaviorConfig& b, const YAML::Node& node) {
    const YAML::Node map = as_mapping(node, "DYNAMIC_MAP of behaviour '" + b.name + "'");
    b.equations.assign(b.states.size(), {});
    b.equation_where.assign(b.states.size(), {});
    std::vector<std::string> variables = b.states;
    variables.insert(variables.end(), b.commands.begin(), b.commands.end());
    variables.push_back("t");
    for (const Field& f : fields_of(map)) {
      const auto state = std::find(b.states.begin(), b.states.end(), f.key);
      if (state == b.states.end())
        fail(f.key_node, "DYNAMIC_MAP: '" + f.key + "' is not a state of behaviour '" + b.name + "' (states: " + join(b.states) + ")" +
                             suggestion(f.key, b.states));
      const std::size_t k = static_cast<std::size_t>(state - b.states.begin());
      b.equations[k] = scalar(f.value, "DYNAMIC_MAP '" + f.key + "'");
      b.equation_where[k] = text_at(f.value);
      try {
        check_expression(b.equations[k], variables, world_.constants);
      } catch (const ExpressionError& e) {
        throw ConfigError(b.equation_where[k].shifted(e.position()),
                          "in the dynamic of '" + f.key + "' ('" + b.equations[k] + "'): " + e.what());
      }
    }
    for (std::size_t k = 0; k < b.states.size(); ++k)
      if (b.equations[k].empty()) fail(map, "DYNAMIC_MAP of behaviour '" + b.name + "': state '" + b.states[k] + "' has no dynamic");
  }

  // ---- agents -----------------------------------------------------------------------------
  void read_agents(const std::vector<Field>& fields) {
    const YAML::Node list = find(fields, "AGENTS")->value;
    if (!list.IsSequence()) fail(list, "AGENTS: expected a list of agents, got " + std::string(kind_of(list)));
    for (const YAML::Node& item : list) {
      if (!item.IsMap()) fail(item, "agent: expected a mapping with agent, BEHAVIOR and INITIAL");
      read_agent_entry(item);
    }
    if (world_.agents.empty()) fail(list, "AGENTS: no agents");
  }

  void read_agent_entry(const YAML::Node& item) {
    const std::vector<Field> af = fields_of(item);
    const Field* name = find(af, "agent");
    if (!name) fail(item, "agent: missing 'agent' (its name)");
    const std::string base = scalar(name->value, "agent name");
    if (base.empty()) fail(name->value, "agent name is empty");

    std::size_t count = 1;
    bool replicated = false;
    if (const Field* f = find(af, "COUNT")) {
      const double n = number(f->value, "COUNT");
      if (n < 1 || n != std::floor(n) || n > 1e7) fail(f->value, "COUNT: expected a whole number >= 1, got " + f->value.Scalar());
      count = static_cast<std::size_t>(n);
      replicated = true;
    }
    const Field* behavior = find(af, "BEHAVIOR");
    if (!behavior) fail(item, "agent '" + base + "': missing BEHAVIOR");
    const std::string behavior_name = scalar(behavior->value, "BEHAVIOR");
    std::vector<std::string> behavior_names;
    for (const BehaviorConfig& b : world_.behaviors) behavior_names.push_back(b.name);
    const auto b = std::find(behavior_names.begin(), behavior_names.end(), behavior_name);
    if (b == behavior_names.end())
      fail(behavior->value, "agent '" + base + "': unknown behaviour '" + behavior_name + "' (defined: " + join(behavior_names) + ")" +
                                suggestion(behavior_name, behavior_names));

    for (const Field& f : af)
      if (std::find(agent_keys.begin(), agent_keys.end(), f.key) == agent_keys.end()) {
        const std::string hint = suggestion(f.key, agent_keys);
        if (!hint.empty()) warn(f.key_node, "unknown key '" + f.key + "' taken as a parameter of agent '" + base + "'" + hint);
      }

    for (std::size_t i = 0; i < count; ++i) {
      AgentConfig agent;
      agent.name = replicated ? base + "_" + std::to_string(i) : base;
      agent.behavior = static_cast<std::size_t>(b - behavior_names.begin());
      agent.where = at(item);
      agent.seed = derive_seed(world_.seed, "agent/" + agent.name);
      for (const AgentConfig& other : world_.agents)
        if (other.name == agent.name) fail(name->value, "duplicate agent name '" + agent.name + "' (first at " + other.where.str() + ")");
      RandomStream random(derive_seed(world_.seed, "config/" + agent.name));
      NamedValues index{{"i", static_cast<double>(i)}};
      read_initial(agent, af, item, index, random);
      read_agent_options(agent, af, index);
      Value::Map parameters;
      NamedValues names = world_.constants;
      names.insert(names.end(), index.begin(), index.end());
      for (const Field& f : af)
        if (std::find(agent_keys.begin(), agent_keys.end(), f.key) == agent_keys.end())
          parameters.push_back({f.key, to_value(f.value, names, &random)});
      agent.parameters = Parameters(Value(std::move(parameters), at(item).str()), "agent '" + agent.name + "'");
      world_.agents.push_back(std::move(agent));
    }
  }

  void read_initial(AgentConfig& agent, const std::vector<Field>& af, const YAML::Node& item, const NamedValues& index,
                    RandomStream& random) const {
    const BehaviorConfig& b = world_.behaviors[agent.behavior];
    const Field* initial = find(af, "INITIAL");
    if (!initial) fail(item, "agent '" + agent.name + "': missing INITIAL (a value for each of: " + join(b.states) + ")");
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
      agent.initial[k] = number(f.value, "INITIAL '" + f.key + "' of agent '" + agent.name + "'", names, &random);
      if (!std::isfinite(agent.initial[k])) fail(f.value, "INITIAL '" + f.key + "' of agent '" + agent.name + "' is not finite");
      given[k] = true;
      names.emplace_back(f.key, agent.initial[k]);
    }
    for (std::size_t k = 0; k < b.states.size(); ++k)
      if (!given[k]) fail(map, "INITIAL of agent '" + agent.name + "': missing state '" + b.states[k] + "'");
  }

  void read_agent_options(AgentConfig& agent, const std::vector<Field>& af, const NamedValues& index) const {
    if (const Field* f = find(af, "SIMULATED")) {
      const std::string text = scalar(f->value, "SIMULATED");
      if (text == "1" || text == "true" || text == "yes") agent.simulated = true;
      else if (text == "0" || text == "false" || text == "no") agent.simulated = false;
      else fail(f->value, "SIMULATED: expected 1 or 0, got '" + text + "'");
      if (!agent.simulated)
        fail(f->value, "agent '" + agent.name + "': SIMULATED: 0 (a real robot) needs the external state receiver, which this build does not have yet");
    }
    if (const Field* f = find(af, "CONTROLLER")) {
      agent.controller = scalar(f->value, "CONTROLLER");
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
      area.radius = evaluate_expression(radius, names, nullptr);
    } catch (const ExpressionError& e) {
      throw ConfigError(text_at(n).shifted(static_cast<int>(prefix.size()) + e.position()),
                        "COMMUNICATION_AREA: bad radius '" + radius + "': " + e.what());
    }
    if (!(area.radius >= 0)) fail(n, "COMMUNICATION_AREA: the radius must be >= 0, got " + radius);
    return area;
  }

  std::string file_;
  LoadOverrides overrides_;
  WorldConfig world_;
};

}  // namespace

std::uint64_t WorldConfig::steps_for(double seconds) const {
  return static_cast<std::uint64_t>(std::llround(seconds / time_step));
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

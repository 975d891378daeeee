// A typed, read-only view of configuration values (agent parameters, world variables) as a
// plugin sees them: numbers, booleans, strings, lists and maps, each remembering where in the
// config file it came from so that a wrong type is reported as file:line:column.
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace ascari {

// Thrown when a value is missing or of the wrong type; what() starts with "file:line:column:".
class ParameterError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class Value {
public:
  struct Scalar {
    std::string text;
    bool has_number = false;
    double number = 0.0;
    std::string number_error;  // why text is not a number, when it looks like an expression
  };
  struct Entry;
  using List = std::vector<Value>;
  using Map = std::vector<Entry>;

  Value() = default;
  Value(std::variant<std::monostate, Scalar, List, Map> content, std::string where)
      : content_(std::move(content)), where_(std::move(where)) {}

  static Value number(double x, std::string where = {}) {
    return Value(Scalar{format_number(x), true, x, {}}, std::move(where));
  }
  static Value text(std::string s, std::string where = {}) {
    return Value(Scalar{std::move(s), false, 0.0, {}}, std::move(where));
  }

  bool is_null() const { return std::holds_alternative<std::monostate>(content_); }
  bool is_scalar() const { return std::holds_alternative<Scalar>(content_); }
  bool is_number() const { return is_scalar() && std::get<Scalar>(content_).has_number; }
  bool is_list() const { return std::holds_alternative<List>(content_); }
  bool is_map() const { return std::holds_alternative<Map>(content_); }
  // "file:line:column" of the value in its config file, or empty for values made in code.
  const std::string& where() const { return where_; }

  double as_number() const {
    const Scalar& s = scalar("a number");
    if (!s.has_number)
      fail("expected a number, got '" + s.text + "'" + (s.number_error.empty() ? "" : " (" + s.number_error + ")"));
    return s.number;
  }
  long long as_integer() const {
    const double x = as_number();
    if (x != std::floor(x) || std::abs(x) > 9.0e15) fail("expected a whole number, got '" + scalar("").text + "'");
    return static_cast<long long>(x);
  }
  bool as_bool() const {
    const std::string& t = scalar("true or false").text;
    if (t == "true" || t == "True" || t == "TRUE" || t == "yes" || t == "on" || t == "1") return true;
    if (t == "false" || t == "False" || t == "FALSE" || t == "no" || t == "off" || t == "0") return false;
    fail("expected true or false, got '" + t + "'");
  }
  const std::string& as_string() const { return scalar("a string").text; }
  const List& as_list() const {
    if (!is_list()) fail("expected a list");
    return std::get<List>(content_);
  }
  const Map& as_map() const {
    if (!is_map()) fail("expected a map");
    return std::get<Map>(content_);
  }

  // Conversion to double, float, integers, bool, std::string, std::vector<T>, std::array<T, N>.
  template <class T>
  T as() const;

  // Map access: find() returns nullptr when the key is absent, at() throws naming the key.
  const Value* find(std::string_view key) const;
  const Value& at(std::string_view key) const;

  [[noreturn]] void fail(const std::string& message) const {
    throw ParameterError((where_.empty() ? std::string() : where_ + ": ") + message);
  }

  static std::string format_number(double x) {
    // Shortest text that reads back as the same double ("100", not "1e+02"), independent of
    // the locale.
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
    return std::string(buffer, result.ptr);
  }

private:
  const Scalar& scalar(const char* expected) const {
    if (!is_scalar()) fail(std::string("expected ") + expected + ", got " + (is_null() ? "nothing" : is_list() ? "a list" : "a map"));
    return std::get<Scalar>(content_);
  }

  std::variant<std::monostate, Scalar, List, Map> content_;
  std::string where_;
};

struct Value::Entry {
  std::string key;
  Value value;
};

inline const Value* Value::find(std::string_view key) const {
  if (!is_map()) return nullptr;
  for (const Entry& e : std::get<Map>(content_))
    if (e.key == key) return &e.value;
  return nullptr;
}

inline const Value& Value::at(std::string_view key) const {
  if (const Value* v = find(key)) return *v;
  fail("missing key '" + std::string(key) + "'");
}

namespace detail {
template <class T> struct is_vector : std::false_type {};
template <class T, class A> struct is_vector<std::vector<T, A>> : std::true_type {};
template <class T> struct is_array : std::false_type {};
template <class T, std::size_t N> struct is_array<std::array<T, N>> : std::true_type {};
}  // namespace detail

template <class T>
T Value::as() const {
  if constexpr (std::is_same_v<T, bool>) {
    return as_bool();
  } else if constexpr (std::is_integral_v<T>) {
    const long long x = as_integer();
    if constexpr (std::is_unsigned_v<T>)
      if (x < 0) fail("expected a non-negative whole number");
    return static_cast<T>(x);
  } else if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(as_number());
  } else if constexpr (std::is_same_v<T, std::string>) {
    return as_string();
  } else if constexpr (detail::is_vector<T>::value) {
    T out;
    for (const Value& item : as_list()) out.push_back(item.as<typename T::value_type>());
    return out;
  } else if constexpr (detail::is_array<T>::value) {
    const List& items = as_list();
    T out{};
    if (items.size() != out.size())
      fail("expected a list of " + std::to_string(out.size()) + " items, got " + std::to_string(items.size()));
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = items[k].as<typename T::value_type>();
    return out;
  } else {
    static_assert(sizeof(T) == 0, "ascari::Value::as<T>: T must be a number, bool, std::string, std::vector or std::array");
  }
}

// The parameters of one agent's control law, or the world variables: a map of named values.
class Parameters {
public:
  Parameters() = default;
  explicit Parameters(Value map, std::string owner) : map_(std::move(map)), owner_(std::move(owner)) {}

  bool contains(std::string_view key) const { return map_.find(key) != nullptr; }
  const Value* find(std::string_view key) const { return map_.find(key); }

  // Required parameter: a missing key is an error naming the owner (e.g. "agent 'r3'").
  template <class T>
  T get(std::string_view key) const {
    if (const Value* v = map_.find(key)) return v->as<T>();
    throw ParameterError((map_.where().empty() ? std::string() : map_.where() + ": ") + owner_ + ": missing parameter '" +
                         std::string(key) + "'");
  }
  template <class T>
  T get(std::string_view key, T fallback) const {
    if (const Value* v = map_.find(key)) return v->as<T>();
    return fallback;
  }
  // The number `key` in [lo, hi], or `fallback` when it is absent; a text, a list or a number
  // out of range fails at its place in the config ("p: expected a number between 0 and 1").
  double number_in(std::string_view key, double fallback, double lo, double hi) const {
    const Value* v = map_.find(key);
    if (!v) return fallback;
    const std::string range = Value::format_number(lo) + " and " + Value::format_number(hi);
    if (!v->is_number())
      v->fail(std::string(key) + ": expected a number between " + range + ", got " +
              (v->is_scalar() ? "'" + v->as_string() + "'" : std::string("a list or map")));
    const double x = v->as_number();
    if (!(x >= lo && x <= hi)) v->fail(std::string(key) + " must be between " + range + ", got " + Value::format_number(x));
    return x;
  }
  std::vector<std::string> keys() const {
    std::vector<std::string> out;
    if (map_.is_map())
      for (const Value::Entry& e : map_.as_map()) out.push_back(e.key);
    return out;
  }
  const Value& value() const { return map_; }
  const std::string& owner() const { return owner_; }

private:
  Value map_{Value::Map{}, {}};
  std::string owner_;
};

}  // namespace ascari

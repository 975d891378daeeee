// Network addresses written as text: "host:port", "[v6]:port".
#pragma once

#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

namespace ascari {

struct EndpointText {
  std::string host;  // empty when the text has none (":7450")
  std::string port;  // empty when the text has none ("localhost")
};

inline EndpointText split_endpoint(std::string_view text) {
  if (!text.empty() && text.front() == '[') {
    const std::size_t close = text.find(']');
    if (close == std::string_view::npos) return {std::string(text), {}};
    const std::string_view rest = text.substr(close + 1);
    return {std::string(text.substr(1, close - 1)), rest.starts_with(":") ? std::string(rest.substr(1)) : std::string()};
  }
  const std::size_t colon = text.rfind(':');
  if (colon == std::string_view::npos) return {std::string(text), {}};
  return {std::string(text.substr(0, colon)), std::string(text.substr(colon + 1))};
}

// A port number 1-65535, or nothing.
inline std::optional<std::uint16_t> parse_port(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const long p = std::strtol(text.c_str(), &end, 10);
  if (*end != '\0' || p < 1 || p > 65535) return std::nullopt;
  return static_cast<std::uint16_t>(p);
}

struct Endpoint {
  std::string host;
  std::uint16_t port = 0;
};

// Both host and port given, or nothing.
inline std::optional<Endpoint> parse_endpoint(std::string_view text) {
  const EndpointText parts = split_endpoint(text);
  const std::optional<std::uint16_t> port = parse_port(parts.port);
  if (parts.host.empty() || !port) return std::nullopt;
  return Endpoint{parts.host, *port};
}

}  // namespace ascari

// A short fingerprint of a file's bytes, so that a server and its agent processes can check
// that they run the same world (not a security measure: the token is).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace ascari {

std::string digest_of(std::string_view bytes);                 // 16 hex digits (FNV-1a, 64 bit)
std::string file_digest(const std::filesystem::path& file);  // throws std::runtime_error
}  // namespace ascari

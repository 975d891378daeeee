// std::streambuf adaptors over bytes in memory, for cereal: a sink appending to a vector
// (whose capacity is reused message after message) and a source reading a span.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <span>
#include <streambuf>
#include <vector>

namespace ascari::detail {

class ByteSink : public std::streambuf {
public:
  explicit ByteSink(std::vector<std::uint8_t>& out) : out_(out) {}

protected:
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    out_.insert(out_.end(), reinterpret_cast<const std::uint8_t*>(s), reinterpret_cast<const std::uint8_t*>(s) + n);
    return n;
  }
  int_type overflow(int_type c) override {
    if (c != traits_type::eof()) out_.push_back(static_cast<std::uint8_t>(c));
    return c;
  }

private:
  std::vector<std::uint8_t>& out_;
};

class ByteSource : public std::streambuf {
public:
  ByteSource() = default;
  explicit ByteSource(std::span<const std::uint8_t> in) { reset(in); }
  void reset(std::span<const std::uint8_t> in) {
    char* begin = const_cast<char*>(reinterpret_cast<const char*>(in.data()));
    setg(begin, begin, begin + in.size());
  }
  std::size_t left() const { return static_cast<std::size_t>(egptr() - gptr()); }

protected:
  // One copy per field: the base class's xsgetn goes through underflow() checks per chunk.
  std::streamsize xsgetn(char* s, std::streamsize n) override {
    const std::streamsize got = std::min<std::streamsize>(n, egptr() - gptr());
    std::memcpy(s, gptr(), static_cast<std::size_t>(got));
    gbump(static_cast<int>(got));
    return got;
  }
};

}  // namespace ascari::detail

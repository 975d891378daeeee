// cereal archives over bytes in memory, for the messages of Sender<T> and Receiver<T>: the same
// bytes as cereal's BinaryOutputArchive/BinaryInputArchive (so peers built either way agree),
// without a std::ostream/std::istream between the archive and the bytes. Decoding a message
// costs a few instructions per field instead of a virtual call and a stream-buffer check.
#pragma once

#include <cereal/cereal.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace ascari::detail {

class ByteOutputArchive : public cereal::OutputArchive<ByteOutputArchive, cereal::AllowEmptyClassElision> {
public:
  // Writes over `buffer` from its start, growing it when needed and never shrinking it, so
  // that a buffer kept from message to message stops allocating: the message is the first
  // written() bytes.
  explicit ByteOutputArchive(std::vector<std::uint8_t>& buffer) : OutputArchive(this), buffer_(buffer) {}

  void saveBinary(const void* data, std::size_t size) {
    if (size == 0) return;  // data may be null then (an empty container's), which memcpy must not see
    if (buffer_.size() - written_ < size) buffer_.resize(std::max(2 * buffer_.size(), written_ + size));
    std::memcpy(buffer_.data() + written_, data, size);
    written_ += size;
  }
  std::span<const std::uint8_t> written() const { return std::span<const std::uint8_t>(buffer_).first(written_); }

private:
  std::vector<std::uint8_t>& buffer_;
  std::size_t written_ = 0;
};

class ByteInputArchive : public cereal::InputArchive<ByteInputArchive, cereal::AllowEmptyClassElision> {
public:
  explicit ByteInputArchive(std::span<const std::uint8_t> in)
      : InputArchive(this), begin_(in.data()), next_(in.data()), end_(in.data() + in.size()) {}

  void loadBinary(void* data, std::size_t size) {
    if (size == 0) return;  // as in saveBinary()
    if (size > left()) throw cereal::Exception(ends_early(size));
    std::memcpy(data, next_, size);
    next_ += size;
  }
  std::size_t left() const { return static_cast<std::size_t>(end_ - next_); }

  // A container announcing more elements than there are bytes left is corrupt (every element
  // takes at least a byte; a container of empty structs, whose elements take none, is the one
  // exception, and is refused too): refused before the container is resized to it.
  void check_size(std::uint64_t elements) const {
    if (elements > left())
      throw cereal::Exception("a container announces " + std::to_string(elements) + " elements at byte " +
                              std::to_string(next_ - begin_) + " with only " + std::to_string(left()) +
                              " bytes left in the message");
  }

private:
  std::string ends_early(std::size_t size) const {
    return "the message ends early: " + std::to_string(size) + " bytes wanted at byte " +
           std::to_string(next_ - begin_) + " of " + std::to_string(end_ - begin_);
  }

  const std::uint8_t* begin_;
  const std::uint8_t* next_;
  const std::uint8_t* end_;
};

// The glue cereal/archives/binary.hpp gives its binary archives, found by argument-dependent
// look-up.
template <class T>
  requires std::is_arithmetic_v<T>
void CEREAL_SAVE_FUNCTION_NAME(ByteOutputArchive& archive, const T& value) {
  archive.saveBinary(std::addressof(value), sizeof(value));
}

template <class T>
  requires std::is_arithmetic_v<T>
void CEREAL_LOAD_FUNCTION_NAME(ByteInputArchive& archive, T& value) {
  archive.loadBinary(std::addressof(value), sizeof(value));
}

template <class T>
void CEREAL_SAVE_FUNCTION_NAME(ByteOutputArchive& archive, const cereal::NameValuePair<T>& pair) {
  archive(pair.value);
}

template <class T>
void CEREAL_LOAD_FUNCTION_NAME(ByteInputArchive& archive, cereal::NameValuePair<T>& pair) {
  archive(pair.value);
}

template <class T>
void CEREAL_SAVE_FUNCTION_NAME(ByteOutputArchive& archive, const cereal::SizeTag<T>& tag) {
  archive(tag.size);
}

template <class T>
void CEREAL_LOAD_FUNCTION_NAME(ByteInputArchive& archive, cereal::SizeTag<T>& tag) {
  archive(tag.size);
  archive.check_size(static_cast<std::uint64_t>(tag.size));
}

template <class T>
void CEREAL_SAVE_FUNCTION_NAME(ByteOutputArchive& archive, const cereal::BinaryData<T>& data) {
  archive.saveBinary(data.data, static_cast<std::size_t>(data.size));
}

template <class T>
void CEREAL_LOAD_FUNCTION_NAME(ByteInputArchive& archive, cereal::BinaryData<T>& data) {
  archive.loadBinary(data.data, static_cast<std::size_t>(data.size));
}

}  // namespace ascari::detail

CEREAL_REGISTER_ARCHIVE(ascari::detail::ByteOutputArchive)
CEREAL_REGISTER_ARCHIVE(ascari::detail::ByteInputArchive)
CEREAL_SETUP_ARCHIVE_TRAITS(ascari::detail::ByteInputArchive, ascari::detail::ByteOutputArchive)

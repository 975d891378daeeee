// cereal archives over bytes in memory, for the messages of Sender<T> and Receiver<T>: the same
// bytes as cereal's BinaryOutputArchive/BinaryInputArchive (so peers built either way agree),
// without a std::ostream/std::istream between the archive and the bytes. Decoding a message
// costs a few instructions per field instead of a virtual call and a stream-buffer check.
#pragma once

#include <cereal/cereal.hpp>
#include <cereal/types/base_class.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace ascari::detail {

// What cereal records in an archive while it writes or reads a value, so that the next value
// depends on it: a class's version (written once per archive), a pointer's id and a polymorphic
// type's name (the smart pointers), a virtual base (serialized once), deferred data. Every message
// is an archive of its own; one reused after a message that met none of these is as a fresh one.
template <class T>
struct pointer_or_wrapper : std::false_type {};
template <class T>
struct pointer_or_wrapper<std::shared_ptr<T>> : std::true_type {};
template <class T>
struct pointer_or_wrapper<std::weak_ptr<T>> : std::true_type {};
template <class T, class D>
struct pointer_or_wrapper<std::unique_ptr<T, D>> : std::true_type {};
template <class T>
struct pointer_or_wrapper<cereal::virtual_base_class<T>> : std::true_type {};
template <class T>
struct pointer_or_wrapper<cereal::DeferredData<T>> : std::true_type {};

template <class T, class Archive>
constexpr bool leaves_state() {
  namespace t = cereal::traits;
  using U = std::remove_cvref_t<T>;
  return pointer_or_wrapper<U>::value || t::has_member_versioned_serialize<U, Archive>::value ||
         t::has_non_member_versioned_serialize<U, Archive>::value || t::has_member_versioned_save<U, Archive>::value ||
         t::has_non_member_versioned_save<U, Archive>::value || t::has_member_versioned_save_minimal<U, Archive>::value ||
         t::has_non_member_versioned_save_minimal<U, Archive>::value || t::has_member_versioned_load<U, Archive>::value ||
         t::has_non_member_versioned_load<U, Archive>::value || t::has_member_versioned_load_minimal<U, Archive>::value ||
         t::has_non_member_versioned_load_minimal<U, Archive>::value;
}

// Set by cereal's prologue() for each value (the free functions below): whether the archive
// met a value that leaves state in it.
class ArchiveState {
public:
  void mark_state_left() { state_left_ = true; }
  bool clean() const { return !state_left_; }

private:
  bool state_left_ = false;
};

class ByteOutputArchive : public cereal::OutputArchive<ByteOutputArchive, cereal::AllowEmptyClassElision>, public ArchiveState {
public:
  // Writes into a buffer of its own from its start, growing it when needed and never
  // shrinking it, so that an archive kept from message to message stops allocating: the
  // message is the first written() bytes.
  ByteOutputArchive() : OutputArchive(this) {}
  // The next message; only while clean().
  void restart() { written_ = 0; }

  void saveBinary(const void* data, std::size_t size) {
    if (size == 0) return;  // data may be null then (an empty container's), which memcpy must not see
    if (buffer_.size() - written_ < size) buffer_.resize(std::max(2 * buffer_.size(), written_ + size));
    std::memcpy(buffer_.data() + written_, data, size);
    written_ += size;
  }
  std::span<const std::uint8_t> written() const { return std::span<const std::uint8_t>(buffer_).first(written_); }

private:
  std::vector<std::uint8_t> buffer_;
  std::size_t written_ = 0;
};

class ByteInputArchive : public cereal::InputArchive<ByteInputArchive, cereal::AllowEmptyClassElision>, public ArchiveState {
public:
  explicit ByteInputArchive(std::span<const std::uint8_t> in) : InputArchive(this) { restart(in); }
  // The next message; only while clean().
  void restart(std::span<const std::uint8_t> in) {
    begin_ = next_ = in.data();
    end_ = in.data() + in.size();
  }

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

  const std::uint8_t* begin_ = nullptr;
  const std::uint8_t* next_ = nullptr;
  const std::uint8_t* end_ = nullptr;
};

// Chosen over cereal's own no-op prologue for these archives: the more constrained template.
template <class Archive, class T>
  requires std::is_base_of_v<ArchiveState, Archive>
void prologue(Archive& archive, const T&) {
  if constexpr (leaves_state<T, Archive>()) archive.mark_state_left();
}

// This thread's archive of a kind, kept for the next message: building and destroying cereal's
// tables for each message cost about 200 instructions, more than reading a small message, and
// the output archive's buffer stays in the cache from one agent's message to the next. Looked up
// once for a batch of messages: each look-up of a thread_local in a plugin is a call, and not
// inlined, so that the compiler keeps the address rather than looking it up again at each use.
template <class Archive>
[[gnu::noinline]] std::optional<Archive>& this_threads_archive() {
  thread_local std::optional<Archive> archive;
  return archive;
}

// The archive for the next message, as a fresh one: the one kept, unless it was left state (or
// a message failed part-way through it).
template <class Archive, class... Target>
Archive& next_archive(std::optional<Archive>& kept, Target&&... target) {
  if (kept && kept->clean()) {
    kept->restart(target...);
  } else {
    kept.emplace(target...);
  }
  return *kept;
}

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

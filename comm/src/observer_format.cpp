#include "observer_format.hpp"

#include "publication.hpp"

#include <cmath>
#include <string>

namespace ascari::observer {

namespace {
void put16(std::uint8_t* p, std::uint16_t v) {
  for (int k = 0; k < 2; ++k) p[k] = static_cast<std::uint8_t>(v >> (8 * k));
}
void put32(std::uint8_t* p, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<std::uint8_t>(v >> (8 * k));
}
void put64(std::uint8_t* p, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) p[k] = static_cast<std::uint8_t>(v >> (8 * k));
}
template <class T>
T get(const std::uint8_t* p) {
  T v = 0;
  for (int k = static_cast<int>(sizeof(T)) - 1; k >= 0; --k) v = static_cast<T>((v << 8) | p[k]);
  return v;
}

void check(bool ok, const std::string& what) {
  if (!ok) throw ProtocolError("payload does not fit its world: " + what);
}

std::vector<std::size_t> offsets(const World& w, bool states) {
  std::vector<std::size_t> out;
  std::size_t at = 0;
  for (const Agent& a : w.agents) {
    out.push_back(at);
    const Behavior& b = w.behaviors[a.behavior];
    at += states ? b.states.size() : b.commands.size();
  }
  out.push_back(at);
  return out;
}
}  // namespace

const char* frame_type_name(FrameType type) {
  switch (type) {
    case FrameType::hello: return "hello";
    case FrameType::world: return "world";
    case FrameType::refusal: return "refusal";
    case FrameType::snapshot: return "snapshot";
    case FrameType::drawings: return "drawings";
    case FrameType::end: return "end";
  }
  return "unknown";
}

void encode_header(const FrameHeader& h, std::span<std::uint8_t, header_size> out) {
  put32(out.data(), magic);
  put16(out.data() + 4, protocol_version);
  put16(out.data() + 6, static_cast<std::uint16_t>(h.type));
  put32(out.data() + 8, h.payload_size);
  put64(out.data() + 12, h.step);
}

FrameHeader decode_header(std::span<const std::uint8_t, header_size> in, std::uint32_t max_payload) {
  if (get<std::uint32_t>(in.data()) != magic) throw ProtocolError("not the ASCARI observer protocol (bad magic bytes)");
  const auto version = get<std::uint16_t>(in.data() + 4);
  if (version != protocol_version)
    throw ProtocolError("observer protocol version " + std::to_string(version) + ", this side speaks version " +
                        std::to_string(protocol_version));
  const auto type = get<std::uint16_t>(in.data() + 6);
  if (type < static_cast<std::uint16_t>(FrameType::hello) || type > static_cast<std::uint16_t>(FrameType::end))
    throw ProtocolError("unknown observer frame type " + std::to_string(type));
  FrameHeader h;
  h.type = static_cast<FrameType>(type);
  h.payload_size = get<std::uint32_t>(in.data() + 8);
  if (h.payload_size > max_payload)
    throw ProtocolError("frame of " + std::to_string(h.payload_size) + " bytes is over the limit of " + std::to_string(max_payload));
  h.step = get<std::uint64_t>(in.data() + 12);
  return h;
}

std::vector<std::size_t> World::state_offsets() const { return offsets(*this, true); }
std::vector<std::size_t> World::command_offsets() const { return offsets(*this, false); }

void World::validate() const {
  check(bounds.empty() || bounds.size() == 4, "bounds of " + std::to_string(bounds.size()) + " numbers");
  for (const Agent& a : agents)
    check(a.behavior < behaviors.size(), "agent '" + a.name + "' has behaviour " + std::to_string(a.behavior) + " of " +
                                             std::to_string(behaviors.size()));
  for (const Obstacle& o : obstacles) {
    check(o.points.size() >= (o.closed ? 3u : 2u), "an obstacle of " + std::to_string(o.points.size()) + " points");
    for (const Point& q : o.points) check(std::isfinite(q.x) && std::isfinite(q.y), "an obstacle with a non-finite point");
  }
}

void Snapshot::validate(const World& world) const {
  const std::size_t n = world.agents.size();
  check(states.size() == world.state_offsets().back(), std::to_string(states.size()) + " state values");
  check(commands.size() == world.command_offsets().back(), std::to_string(commands.size()) + " command values");
  for (std::uint32_t i : frozen) check(i < n, "frozen agent " + std::to_string(i));
  for (const Event& e : events) {
    check(e.kind <= Event::Kind::dropped, "event kind " + std::to_string(static_cast<int>(e.kind)));
    check(e.sender < n && e.receiver < n, "event between agents " + std::to_string(e.sender) + " and " + std::to_string(e.receiver));
    check(e.topic < names.size() && e.reason < names.size(), "event name index out of range");
  }
  for (const Hearing& h : hearing) {
    check(h.sender < n, "hearing of agent " + std::to_string(h.sender));
    for (std::uint32_t r : h.receivers) check(r < n, "agent " + std::to_string(h.sender) + " heard by agent " + std::to_string(r));
  }
}

void DrawingSet::validate(const World& world) const {
  for (const Layer& l : layers) {
    check(l.agent < world.agents.size() + world.world_plugins.size(), "layer '" + l.name + "' of agent " + std::to_string(l.agent));
    for (const Shape& s : l.shapes)
      if (const std::string fault = shape_fault(s); !fault.empty()) check(false, fault + " in layer '" + l.name + "'");
  }
}

void FrameSplitter::append(std::span<const std::uint8_t> bytes) {
  if (begin_ > 0 && begin_ == bytes_.size()) {
    bytes_.clear();
    begin_ = 0;
  } else if (begin_ > (1u << 20) && begin_ * 2 > bytes_.size()) {
    bytes_.erase(bytes_.begin(), bytes_.begin() + static_cast<std::ptrdiff_t>(begin_));
    begin_ = 0;
  }
  bytes_.insert(bytes_.end(), bytes.begin(), bytes.end());
}

std::optional<FrameSplitter::Frame> FrameSplitter::next() {
  if (pending() < header_size) return std::nullopt;
  const FrameHeader h = decode_header(std::span<const std::uint8_t, header_size>(bytes_.data() + begin_, header_size), max_payload_);
  if (pending() < header_size + h.payload_size) return std::nullopt;
  const Frame f{h, std::span<const std::uint8_t>(bytes_.data() + begin_ + header_size, h.payload_size)};
  begin_ += header_size + h.payload_size;
  return f;
}

}  // namespace ascari::observer

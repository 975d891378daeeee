#include "record_replay.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace ascari::viewer {

namespace {
std::vector<std::string_view> cells(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (std::size_t k = 0; k <= line.size(); ++k)
    if (k == line.size() || line[k] == ',') {
      out.push_back(line.substr(start, k - start));
      start = k + 1;
    }
  return out;
}

double number(std::string_view text, const std::string& where) {
  if (text.empty()) return std::numeric_limits<double>::quiet_NaN();
  double x = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), x);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size())
    throw std::runtime_error(where + ": expected a number, got '" + std::string(text) + "'");
  return x;
}
}  // namespace

Record load_record(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the record file");
  Record r;
  std::string line;
  if (!std::getline(in, line) || line.rfind("t,agent", 0) != 0)
    throw std::runtime_error(path + ":1: not a record file (its header must start with t,agent)");
  const std::vector<std::string_view> header = cells(line);
  for (std::size_t k = 2; k < header.size(); ++k) r.columns.emplace_back(header[k]);
  std::size_t row_in_frame = 0;
  std::string frame_time;
  for (std::size_t number_of_line = 2; std::getline(in, line); ++number_of_line) {
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(number_of_line);
    const std::vector<std::string_view> c = cells(line);
    if (c.size() != r.columns.size() + 2)
      throw std::runtime_error(where + ": " + std::to_string(c.size()) + " cells, the header has " + std::to_string(r.columns.size() + 2));
    if (c[0] != frame_time) {
      if (!r.times.empty() && row_in_frame != r.agents.size())
        throw std::runtime_error(where + ": the frame at t = " + frame_time + " has " + std::to_string(row_in_frame) + " agents, the first has " +
                                 std::to_string(r.agents.size()));
      frame_time = std::string(c[0]);
      const double t = number(c[0], where);
      if (!r.times.empty() && !(t > r.times.back())) throw std::runtime_error(where + ": time goes backwards");
      r.times.push_back(t);
      row_in_frame = 0;
    }
    if (r.times.size() == 1) {
      r.agents.emplace_back(c[1]);
    } else if (row_in_frame >= r.agents.size() || c[1] != r.agents[row_in_frame]) {
      throw std::runtime_error(where + ": agent '" + std::string(c[1]) + "' where the first frame has " +
                               (row_in_frame < r.agents.size() ? "'" + r.agents[row_in_frame] + "'" : std::string("no more agents")));
    }
    for (std::size_t k = 2; k < c.size(); ++k) r.values.push_back(number(c[k], where));
    ++row_in_frame;
  }
  if (r.times.empty()) throw std::runtime_error(path + ": the record has no rows");
  if (row_in_frame != r.agents.size()) throw std::runtime_error(path + ": the last frame is cut short");
  return r;
}

observer::World record_world(const Record& record, const observer::World* config) {
  if (!config) {
    observer::World w;
    w.config = "(record only)";
    w.behaviors.push_back({"recorded", record.columns, {}});
    for (const std::string& name : record.agents) w.agents.push_back({name, 0, std::numeric_limits<double>::infinity(), {}, false, {}});
    return w;
  }
  observer::World w = *config;
  w.agents.clear();
  for (const std::string& name : record.agents) {
    const auto it = std::find_if(config->agents.begin(), config->agents.end(), [&](const observer::Agent& a) { return a.name == name; });
    if (it == config->agents.end()) throw std::runtime_error("the record has agent '" + name + "', which " + config->config + " does not");
    for (const std::string& state : config->behaviors[it->behavior].states)
      if (std::find(record.columns.begin(), record.columns.end(), state) == record.columns.end())
        throw std::runtime_error("the record has no column '" + state + "' for agent '" + name + "'");
    w.agents.push_back(*it);
  }
  return w;
}

ReplayPlayer::ReplayPlayer(Scene& scene, Record record, observer::World world, QObject* parent)
    : QObject(parent), scene_(scene), record_(std::move(record)) {
  for (const observer::Agent& a : world.agents)
    for (const std::string& state : world.behaviors[a.behavior].states)
      columns_.push_back(static_cast<std::size_t>(std::find(record_.columns.begin(), record_.columns.end(), state) - record_.columns.begin()));
  snapshot_.commands.assign(world.command_offsets().back(), std::numeric_limits<double>::quiet_NaN());  // not recorded
  scene_.set_world(std::move(world));
  timer_.setInterval(33);
  connect(&timer_, &QTimer::timeout, this, &ReplayPlayer::advance);
  show(0);
}

std::size_t ReplayPlayer::frame_at(double t) const {
  const auto it = std::lower_bound(record_.times.begin(), record_.times.end(), t - 1e-9);
  return std::min(static_cast<std::size_t>(it - record_.times.begin()), record_.frames() - 1);
}

void ReplayPlayer::play() {
  if (frame_ + 1 >= record_.frames()) seek(0);
  clock_ = record_.times[frame_];
  last_wall_ = wall_seconds();
  timer_.start();
  emit playing_changed(true);
}

void ReplayPlayer::pause() {
  timer_.stop();
  emit playing_changed(false);
}

void ReplayPlayer::set_speed(double speed) { speed_ = speed; }

void ReplayPlayer::seek(std::size_t frame) {
  frame = std::min(frame, record_.frames() - 1);
  if (frame == frame_ + 1) return show(frame);
  // Anywhere else: the trails are rebuilt from the frames of the last trail_seconds.
  scene_.clear_trails();
  std::size_t from = frame;
  while (from > 0 && record_.times[from - 1] >= record_.times[frame] - scene_.trail_seconds) --from;
  for (std::size_t k = from; k <= frame; ++k) show(k);
  clock_ = record_.times[frame];
}

void ReplayPlayer::advance() {
  const double now = wall_seconds();
  clock_ += (now - last_wall_) * speed_;
  last_wall_ = now;
  std::size_t next = frame_;
  while (next + 1 < record_.frames() && record_.times[next + 1] <= clock_) ++next;
  // Every frame passed goes through the scene, so that trails are whole at any speed.
  for (std::size_t k = frame_ + 1; k <= next; ++k) show(k);
  if (frame_ + 1 >= record_.frames()) pause();
}

void ReplayPlayer::show(std::size_t frame) {
  frame_ = frame;
  const std::size_t width = record_.columns.size();
  const std::size_t agents_in_record = record_.agents.size();
  snapshot_.time = record_.times[frame];
  snapshot_.states.clear();
  std::size_t k = 0;
  for (std::size_t i = 0; i < scene_.world().agents.size(); ++i)
    for (std::size_t s = 0; s < scene_.world().behaviors[scene_.world().agents[i].behavior].states.size(); ++s, ++k)
      snapshot_.states.push_back(record_.values[(frame * agents_in_record + i) * width + columns_[k]]);
  snapshot_.paused = !timer_.isActive();
  snapshot_.speed = speed_;
  snapshot_.rtf = timer_.isActive() ? speed_ : 0;
  const double dt = scene_.world().time_step;
  const std::uint64_t step = dt > 0 ? static_cast<std::uint64_t>(std::llround(snapshot_.time / dt)) : frame;
  scene_.update(snapshot_, step, wall_seconds());
  emit frame_changed();
}

}  // namespace ascari::viewer

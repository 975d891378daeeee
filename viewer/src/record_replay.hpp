// Playing a record file (ascari-server --record, docs/running.md) with no server: the CSV is
// read whole, cut into frames (the rows of one time), and played forwards at a chosen speed,
// paused, or sought to any frame. The world comes from the config when one is given (for
// behaviours, communication areas and parameters), else from the record's header alone.
#pragma once

#include "scene.hpp"

#include <QObject>
#include <QTimer>

#include <string>
#include <vector>

namespace ascari::viewer {

struct Record {
  std::vector<std::string> columns;  // the state names, after t and agent
  std::vector<std::string> agents;   // in the order of each frame's rows
  std::vector<double> times;         // per frame
  std::vector<double> values;        // frame by frame, agent by agent, column by column; NaN for an empty cell
  std::size_t frames() const { return times.size(); }
};

// Throws std::runtime_error naming the file and line of what is wrong.
Record load_record(const std::string& path);

// The world to play `record` in: the agents of `config` that the record has, in the record's
// order, or (config null) one behaviour with every column as a state. Throws
// std::runtime_error when the record does not fit the config.
observer::World record_world(const Record& record, const observer::World* config);

class ReplayPlayer : public QObject {
  Q_OBJECT

public:
  // Shows frame 0 at once.
  ReplayPlayer(Scene& scene, Record record, observer::World world, QObject* parent = nullptr);

  const Record& record() const { return record_; }
  std::size_t frame() const { return frame_; }
  bool playing() const { return timer_.isActive(); }
  double speed() const { return speed_; }
  // The first frame at or after simulated time t (the last one past the end).
  std::size_t frame_at(double t) const;

public slots:
  void play();
  void pause();
  void seek(std::size_t frame);
  void set_speed(double speed);

signals:
  void frame_changed();
  void playing_changed(bool playing);

private:
  void advance();
  void show(std::size_t frame);

  Scene& scene_;
  Record record_;
  std::vector<std::size_t> columns_;  // per agent and state: the record column; flattened like a snapshot
  observer::Snapshot snapshot_;
  std::size_t frame_ = 0;
  double speed_ = 1;
  double clock_ = 0;        // simulated time being played
  double last_wall_ = 0;
  QTimer timer_;
};

}  // namespace ascari::viewer

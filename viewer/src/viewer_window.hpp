// The viewer's window: the world view, a toolbar (fit all, follow, layers, save the view as
// PNG), a panel with the selected agent's state, command and parameters, and for a replay the
// player's controls (play/pause, seek, speed).
#pragma once

#include "observer_client.hpp"
#include "record_replay.hpp"
#include "world_view.hpp"

#include <QAction>
#include <QLabel>
#include <QMainWindow>
#include <QMenu>
#include <QPlainTextEdit>
#include <QTimer>

namespace ascari::viewer {

class ViewerWindow : public QMainWindow {
  Q_OBJECT

public:
  explicit ViewerWindow(Scene& scene, QWidget* parent = nullptr);
  WorldView& view() { return *view_; }
  // Live: states from a server.
  void watch(ObserverClient& client);
  // Replay: states from a record, with the player's controls.
  void play(ReplayPlayer& player);

private:
  void add_layer_toggles();
  void forget_layer_toggles();  // a new world: its drawing layers are not known yet
  void refresh_info();

  Scene& scene_;
  WorldView* view_;
  QMenu* layers_;
  std::vector<QAction*> drawing_toggles_;  // one per drawing layer known, in the scene's order
  QAction* follow_;
  QPlainTextEdit* info_;
  QLabel* status_;
  QTimer info_timer_;
};

}  // namespace ascari::viewer

// The widget that shows a Scene: drag to pan, wheel to zoom around the pointer, F (or
// fit_all) to see everything, click an agent to select it, follow the selected agent.
#pragma once

#include "scene_painter.hpp"

#include <QTimer>
#include <QWidget>

#include <optional>

namespace ascari::viewer {

class WorldView : public QWidget {
  Q_OBJECT

public:
  explicit WorldView(Scene& scene, QWidget* parent = nullptr);

  PaintOptions& options() { return options_; }
  ViewTransform transform() const { return current(); }
  void fit_all();
  void set_follow(bool follow);
  bool following() const { return follow_; }
  void select(std::optional<std::size_t> agent);
  std::optional<std::size_t> selected() const { return options_.selected; }
  // The view as drawn now, at its size.
  QImage image() const;

public slots:
  // A new world: the next state is fitted into the view.
  void world_changed();
  // New states or drawings: repaint (and keep the followed agent in the middle).
  void scene_changed();

signals:
  void selection_changed();
  void following_changed(bool following);

protected:
  void paintEvent(QPaintEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;

private:
  ViewTransform current() const;  // the transform at the widget's size (also when hidden)
  void follow_selected();
  void zoom(double factor, QPointF around);

  Scene& scene_;
  ViewTransform view_;  // its width and height are not kept: see current()
  PaintOptions options_;
  bool follow_ = false;
  bool fitted_ = false;
  bool moved_ = false;  // panned or zoomed since the last fit: a resize keeps the view
  QPointF pressed_at_, last_mouse_;
  bool dragging_ = false;
  QTimer fade_;  // repaints while message flashes fade out
  // New states repaint at most 30 times a second, and leave at least three times the time the
  // last frame took to paint free: a viewer of a large world paints a quarter of the time at
  // most, so that on a small machine it does not starve the simulation.
  QTimer repaint_;
  double painted_at_ = 0, paint_seconds_ = 0;
  void schedule_repaint();
};

}  // namespace ascari::viewer

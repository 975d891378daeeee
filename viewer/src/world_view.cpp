#include "world_view.hpp"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPaintEvent>
#include <QWheelEvent>

#include <cmath>

namespace ascari::viewer {

WorldView::WorldView(Scene& scene, QWidget* parent) : QWidget(parent), scene_(scene) {
  setFocusPolicy(Qt::StrongFocus);
  setMinimumSize(320, 240);
  fade_.setInterval(33);
  connect(&fade_, &QTimer::timeout, this, [this] {
    scene_.expire_flashes(wall_seconds());
    if (scene_.flashes().empty()) fade_.stop();
    schedule_repaint();
  });
  repaint_.setSingleShot(true);
  connect(&repaint_, &QTimer::timeout, this, qOverload<>(&QWidget::update));
}

void WorldView::fit_all() {
  if (const std::optional<Extent> e = scene_.extent()) {
    view_ = ViewTransform::fit(*e, width(), height());
    fitted_ = true;
    moved_ = false;
  }
  update();
}

void WorldView::set_follow(bool follow) {
  if (follow_ != follow) {
    follow_ = follow;
    emit following_changed(follow_);
  }
  follow_selected();
  update();
}

void WorldView::select(std::optional<std::size_t> agent) {
  if (agent && *agent >= scene_.world().agents.size()) agent.reset();
  options_.selected = agent;
  follow_selected();
  update();
  emit selection_changed();
}

QImage WorldView::image() const {
  PaintOptions o = options_;
  o.now = wall_seconds();
  return render_scene(scene_, current(), o);
}

void WorldView::world_changed() {
  fitted_ = false;
  options_.selected.reset();
  emit selection_changed();
  scene_changed();
}

void WorldView::scene_changed() {
  if (!fitted_ && scene_.has_state()) fit_all();
  follow_selected();
  if (!scene_.flashes().empty() && !fade_.isActive()) fade_.start();
  schedule_repaint();
}

void WorldView::schedule_repaint() {
  if (repaint_.isActive()) return;
  const double gap = std::max(1.0 / 30, 3 * paint_seconds_), since = wall_seconds() - painted_at_;
  repaint_.start(static_cast<int>(std::max(0.0, gap - since) * 1000));
}

void WorldView::follow_selected() {
  if (!follow_ || !options_.selected) return;
  if (const std::optional<Pose> p = scene_.pose(*options_.selected)) {
    view_.cx = p->x;
    view_.cy = p->y;
  }
}

void WorldView::zoom(double factor, QPointF around) {
  // The world point under `around` stays where it is (the middle when following).
  const Point before = current().to_world(around);
  view_.scale = std::clamp(view_.scale * factor, 1e-4, 1e6);
  moved_ = true;
  const Point after = current().to_world(around);
  view_.cx += before.x - after.x;
  view_.cy += before.y - after.y;
  follow_selected();
  update();
}

void WorldView::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  options_.now = wall_seconds();
  paint_scene(painter, scene_, current(), options_);
  painted_at_ = wall_seconds();
  paint_seconds_ = painted_at_ - options_.now;
}

void WorldView::resizeEvent(QResizeEvent*) {
  if (fitted_ && !moved_) fit_all();
}

ViewTransform WorldView::current() const {
  ViewTransform v = view_;
  v.width = width();
  v.height = height();
  return v;
}

void WorldView::mousePressEvent(QMouseEvent* e) {
  pressed_at_ = last_mouse_ = e->localPos();
  dragging_ = false;
}

void WorldView::mouseMoveEvent(QMouseEvent* e) {
  if (!(e->buttons() & Qt::LeftButton)) return;
  const QPointF delta = e->localPos() - last_mouse_;
  last_mouse_ = e->localPos();
  if (!dragging_ && (e->localPos() - pressed_at_).manhattanLength() < 4) return;
  dragging_ = true;
  set_follow(false);  // dragging the view away ends following
  moved_ = true;
  view_.cx -= delta.x() / view_.scale;
  view_.cy += delta.y() / view_.scale;
  update();
}

void WorldView::mouseReleaseEvent(QMouseEvent* e) {
  if (dragging_ || e->button() != Qt::LeftButton) return;
  const Point at = current().to_world(e->localPos());
  select(scene_.agent_at(at.x, at.y, 12 / view_.scale));
}

void WorldView::wheelEvent(QWheelEvent* e) { zoom(std::pow(1.0015, e->angleDelta().y()), e->position()); }

void WorldView::keyPressEvent(QKeyEvent* e) {
  switch (e->key()) {
    case Qt::Key_F: fit_all(); break;
    case Qt::Key_Plus:
    case Qt::Key_Equal: zoom(1.25, QPointF(width() / 2.0, height() / 2.0)); break;
    case Qt::Key_Minus: zoom(0.8, QPointF(width() / 2.0, height() / 2.0)); break;
    default: QWidget::keyPressEvent(e);
  }
}

}  // namespace ascari::viewer

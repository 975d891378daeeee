#include "viewer_window.hpp"

#include <QComboBox>
#include <QDockWidget>
#include <QFileDialog>
#include <QMessageBox>
#include <QSlider>
#include <QStatusBar>
#include <QToolBar>
#include <QToolButton>

#include <cmath>

namespace ascari::viewer {

namespace {
QString number_text(double x) { return std::isnan(x) ? QString("n/a") : QString::number(x, 'g', 6); }

QString name_values(const std::vector<std::string>& names, std::span<const double> values) {
  QString out;
  for (std::size_t k = 0; k < names.size() && k < values.size(); ++k)
    out += QString("  %1 = %2\n").arg(QString::fromStdString(names[k]), number_text(values[k]));
  return out.isEmpty() ? QString("  (none)\n") : out;
}
}  // namespace

ViewerWindow::ViewerWindow(Scene& scene, QWidget* parent)
    : QMainWindow(parent), scene_(scene), view_(new WorldView(scene, this)), layers_(new QMenu("Layers", this)),
      info_(new QPlainTextEdit(this)), status_(new QLabel(this)) {
  setWindowTitle("ASCARI viewer");
  setCentralWidget(view_);

  QToolBar* tools = addToolBar("View");
  tools->setMovable(false);
  QAction* fit = tools->addAction("Fit all", view_, &WorldView::fit_all);
  fit->setShortcut(Qt::Key_F);
  fit->setToolTip("Show the whole world (F)");
  follow_ = tools->addAction("Follow");
  follow_->setCheckable(true);
  follow_->setEnabled(false);
  follow_->setToolTip("Keep the selected agent in the middle");
  connect(follow_, &QAction::toggled, view_, &WorldView::set_follow);
  connect(view_, &WorldView::following_changed, follow_, [this](bool on) {
    const QSignalBlocker quiet(follow_);
    follow_->setChecked(on);
  });
  auto* layers_button = new QToolButton(this);
  layers_button->setText("Layers");
  layers_button->setMenu(layers_);
  layers_button->setPopupMode(QToolButton::InstantPopup);
  tools->addWidget(layers_button);
  for (Layer l : all_layers) {
    QAction* a = layers_->addAction(layer_name(l));
    a->setCheckable(true);
    a->setChecked(view_->options().layers[l]);
    connect(a, &QAction::toggled, this, [this, l](bool on) {
      view_->options().layers.set(l, on);
      view_->update();
    });
  }
  layers_->addSeparator();
  QAction* save = tools->addAction("Save view...", this, [this] {
    const QString file = QFileDialog::getSaveFileName(this, "Save the view", "view.png", "PNG images (*.png)");
    if (!file.isEmpty() && !view_->image().save(file, "PNG")) QMessageBox::warning(this, "ASCARI viewer", "Cannot write " + file);
  });
  save->setShortcut(QKeySequence::Save);

  auto* dock = new QDockWidget("Agent", this);
  dock->setObjectName("agent");
  info_->setReadOnly(true);
  info_->setFont(QFont("DejaVu Sans Mono", 9));
  info_->setPlaceholderText("Click an agent to see its state, command and parameters.");
  dock->setWidget(info_);
  addDockWidget(Qt::RightDockWidgetArea, dock);
  statusBar()->addWidget(status_, 1);

  connect(view_, &WorldView::selection_changed, this, [this] {
    follow_->setEnabled(view_->selected().has_value());
    if (!view_->selected()) view_->set_follow(false);
    refresh_info();
  });
  // The panel follows the selected agent's state ten times a second.
  info_timer_.setInterval(100);
  connect(&info_timer_, &QTimer::timeout, this, [this] {
    add_layer_toggles();
    refresh_info();
  });
  info_timer_.start();
  resize(1100, 760);
}

void ViewerWindow::watch(ObserverClient& client) {
  connect(&client, &ObserverClient::world_changed, view_, &WorldView::world_changed);
  connect(&client, &ObserverClient::world_changed, this, &ViewerWindow::forget_layer_toggles);
  connect(&client, &ObserverClient::scene_changed, view_, &WorldView::scene_changed);
  connect(&client, &ObserverClient::status_changed, status_, &QLabel::setText);
  status_->setText(client.status());
  view_->options().caption = "live from " + client.address();
}

void ViewerWindow::play(ReplayPlayer& player) {
  QToolBar* bar = new QToolBar("Replay", this);
  bar->setMovable(false);
  addToolBar(Qt::BottomToolBarArea, bar);
  QAction* toggle = bar->addAction(player.playing() ? "Pause" : "Play");
  toggle->setShortcut(Qt::Key_Space);
  connect(toggle, &QAction::triggered, &player, [&player] { player.playing() ? player.pause() : player.play(); });
  connect(&player, &ReplayPlayer::playing_changed, toggle, [toggle](bool playing) { toggle->setText(playing ? "Pause" : "Play"); });
  auto* slider = new QSlider(Qt::Horizontal, this);
  slider->setRange(0, static_cast<int>(player.record().frames()) - 1);
  bar->addWidget(slider);
  auto* clock = new QLabel(this);
  bar->addWidget(clock);
  auto* speed = new QComboBox(this);
  for (double x : {0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0}) speed->addItem(QString::number(x) + "\u00d7", x);
  speed->setCurrentIndex(speed->findData(player.speed()) >= 0 ? speed->findData(player.speed()) : 3);
  bar->addWidget(speed);
  connect(speed, qOverload<int>(&QComboBox::currentIndexChanged), &player,
          [&player, speed](int) { player.set_speed(speed->currentData().toDouble()); });
  connect(slider, &QSlider::valueChanged, &player, [&player](int v) {
    if (static_cast<std::size_t>(v) != player.frame()) player.seek(static_cast<std::size_t>(v));
  });
  const double end = player.record().times.back();
  const auto show_clock = [&player, slider, clock, end] {
    const QSignalBlocker quiet(slider);
    slider->setValue(static_cast<int>(player.frame()));
    clock->setText(QString(" t = %1 / %2 s ").arg(player.record().times[player.frame()], 0, 'f', 2).arg(end, 0, 'f', 2));
  };
  connect(&player, &ReplayPlayer::frame_changed, view_, &WorldView::scene_changed);
  connect(&player, &ReplayPlayer::frame_changed, this, show_clock);
  show_clock();
  view_->world_changed();
}

void ViewerWindow::forget_layer_toggles() {
  for (QAction* a : drawing_toggles_) delete a;
  drawing_toggles_.clear();
}

void ViewerWindow::add_layer_toggles() {
  const std::vector<std::string>& names = scene_.drawing_layers();
  while (drawing_toggles_.size() < names.size()) {
    const std::string name = names[drawing_toggles_.size()];
    QAction* a = layers_->addAction("drawing: " + QString::fromStdString(name));
    drawing_toggles_.push_back(a);
    a->setCheckable(true);
    a->setChecked(!view_->options().layers.hidden_drawings.count(name));
    connect(a, &QAction::toggled, this, [this, name](bool on) {
      if (on) view_->options().layers.hidden_drawings.erase(name);
      else view_->options().layers.hidden_drawings.insert(name);
      view_->update();
    });
  }
}

void ViewerWindow::refresh_info() {
  const std::optional<std::size_t> i = view_->selected();
  if (!i || !scene_.has_state()) {
    info_->clear();
    return;
  }
  const observer::World& w = scene_.world();
  const observer::Agent& a = w.agents[*i];
  const observer::Behavior& b = w.behaviors[a.behavior];
  QString text = QString("%1\nbehaviour %2\n").arg(QString::fromStdString(a.name), QString::fromStdString(b.name));
  if (!a.controller.empty())
    text += QString("controller %1 (%2)\n").arg(QString::fromStdString(a.controller), a.process ? "agent process" : "in the server");
  if (std::isfinite(a.radius)) text += QString("communication area circle(%1)\n").arg(number_text(a.radius));
  if (std::find(scene_.snapshot().frozen.begin(), scene_.snapshot().frozen.end(), *i) != scene_.snapshot().frozen.end())
    text += "frozen: its agent process was lost\n";
  text += QString("\nstate at t = %1 s\n").arg(scene_.snapshot().time, 0, 'f', 3) + name_values(b.states, scene_.state(*i));
  text += "\ncommand\n" + name_values(b.commands, scene_.command(*i));
  text += "\nparameters\n";
  for (const observer::Setting& p : a.parameters) text += QString("  %1: %2\n").arg(QString::fromStdString(p.key), QString::fromStdString(p.text));
  if (a.parameters.empty()) text += "  (none)\n";
  if (info_->toPlainText() != text) info_->setPlainText(text);
}

}  // namespace ascari::viewer

#include "launcher_window.hpp"

#include "observer_control.hpp"

#include <QCloseEvent>
#include <QFile>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSpinBox>
#include <QSplitter>
#include <QStatusBar>
#include <QVBoxLayout>

#include <cmath>

namespace ascari::gui {

namespace {
QString speed_name(double speed) { return speed <= 0 ? QString("max") : QString::number(speed) + "\u00d7"; }

QString read_port(const QString& file) {
  QFile f(file);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QString::fromUtf8(f.readAll()).trimmed();
}

QString join(const std::vector<std::string>& names) {
  QStringList out;
  for (const std::string& n : names) out << QString::fromStdString(n);
  return out.join(", ");
}
}  // namespace

const std::vector<double>& speed_notches() {
  static const std::vector<double> notches = {0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 0};
  return notches;
}

LauncherWindow::LauncherWindow(QString bin, QWidget* parent) : QMainWindow(parent), bin_(std::move(bin)) {
  build();
  ports_timer_.setInterval(20);
  connect(&ports_timer_, &QTimer::timeout, this, &LauncherWindow::watch_ports);
  status_timer_.setInterval(200);
  connect(&status_timer_, &QTimer::timeout, this, [this] {
    if (control_.connected() && control_.waiting() == 0) control_.send("status");
  });
  // Agent processes leave with their server; whatever is still there 3 s later is killed.
  reaper_.setSingleShot(true);
  reaper_.setInterval(3000);
  connect(&reaper_, &QTimer::timeout, this, [this] {
    for (ChildProcess* c : children_)
      if (!c->done() && c != server_ && !c->label().startsWith("viewer")) c->kill();
  });
  connect(&control_, &ControlClient::status, this, [this](const RunStatus& s) {
    status_ = s;
    show_status();
  });
  connect(&control_, &ControlClient::replied, this, [this](const QString& command, bool ok, const QString& text) {
    if (!ok) statusBar()->showMessage(command + ": " + text, 5000);
  });
}

LauncherWindow::~LauncherWindow() {
  stop_all_now();
  for (ChildProcess* c : children_) c->disconnect(this);
}

void LauncherWindow::build() {
  setWindowTitle("ASCARI");
  auto* central = new QWidget(this);
  auto* top = new QVBoxLayout(central);

  auto* file_row = new QHBoxLayout;
  path_ = new QLineEdit(this);
  path_->setReadOnly(true);
  path_->setPlaceholderText("no config open");
  auto* browse = new QPushButton("Open...", this);
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString file = QFileDialog::getOpenFileName(this, "Open a world config", QString(), "World configs (*.yaml *.yml)");
    if (!file.isEmpty()) open(file);
  });
  file_row->addWidget(new QLabel("Config:", this));
  file_row->addWidget(path_, 1);
  file_row->addWidget(browse);
  top->addLayout(file_row);

  auto* split = new QSplitter(Qt::Horizontal, this);
  top->addWidget(split, 1);

  // Left: what the config holds.
  auto* world_box = new QWidget(this);
  auto* world_layout = new QVBoxLayout(world_box);
  world_layout->setContentsMargins(0, 0, 0, 0);
  auto* agents_group = new QGroupBox("Agents (tick those that take part)", this);
  auto* agents_layout = new QVBoxLayout(agents_group);
  agents_ = new QTableWidget(0, 5, this);
  agents_->setHorizontalHeaderLabels({"agent", "count", "behaviour", "controller", "control law runs"});
  agents_->horizontalHeader()->setStretchLastSection(true);
  agents_->verticalHeader()->hide();
  agents_->setSelectionMode(QAbstractItemView::NoSelection);
  agents_layout->addWidget(agents_);
  world_layout->addWidget(agents_group, 3);
  auto* behaviors_group = new QGroupBox("Behaviours", this);
  auto* behaviors_layout = new QVBoxLayout(behaviors_group);
  behaviors_ = new QTreeWidget(this);
  behaviors_->setHeaderLabels({"behaviour", "states", "commands", "dynamics"});
  behaviors_->setRootIsDecorated(false);
  behaviors_layout->addWidget(behaviors_);
  world_layout->addWidget(behaviors_group, 1);
  split->addWidget(world_box);

  // Right: the run, its processes and their output.
  auto* run_box = new QWidget(this);
  auto* run_layout = new QVBoxLayout(run_box);
  run_layout->setContentsMargins(0, 0, 0, 0);
  auto* settings = new QGroupBox("Run", this);
  auto* form = new QFormLayout(settings);
  placement_ = new QComboBox(this);
  placement_->addItem("as the config says", "");
  placement_->addItem("each in an agent process", "all");
  placement_->addItem("all in the server", "none");
  form->addRow("Control laws:", placement_);
  duration_ = new QDoubleSpinBox(this);
  duration_->setRange(0, 1e9);
  duration_->setDecimals(1);
  duration_->setSuffix(" s");
  duration_->setSpecialValueText("the config's DURATION");
  form->addRow("Duration:", duration_);
  auto* speed_row = new QHBoxLayout;
  speed_ = new QSlider(Qt::Horizontal, this);
  speed_->setRange(0, static_cast<int>(speed_notches().size()) - 1);
  speed_->setTickPosition(QSlider::TicksBelow);
  speed_->setPageStep(1);
  speed_label_ = new QLabel(this);
  speed_label_->setMinimumWidth(50);
  speed_row->addWidget(speed_, 1);
  speed_row->addWidget(speed_label_);
  for (double notch : {1.0, 10.0, 0.0}) {
    auto* b = new QPushButton(speed_name(notch), this);
    b->setMaximumWidth(48);
    connect(b, &QPushButton::clicked, this, [this, notch] { set_speed(notch); });
    speed_row->addWidget(b);
  }
  form->addRow("Speed (real-time factor):", speed_row);
  connect(speed_, &QSlider::valueChanged, this, [this](int) {
    speed_label_->setText(speed_name(speed()));
    if (running()) control_.send(QString::fromStdString("speed " + speed_text(speed())));
  });
  start_paused_ = new QCheckBox("start paused", this);
  form->addRow("", start_paused_);
  run_layout->addWidget(settings);

  auto* buttons = new QHBoxLayout;
  start_ = new QPushButton("Start", this);
  stop_ = new QPushButton("Stop", this);
  pause_ = new QPushButton("Pause", this);
  step_ = new QPushButton("Step", this);
  resume_ = new QPushButton("Resume", this);
  viewer_ = new QPushButton("Add viewer", this);
  for (QPushButton* b : {start_, stop_, pause_, step_, resume_, viewer_}) buttons->addWidget(b);
  connect(start_, &QPushButton::clicked, this, &LauncherWindow::start);
  connect(stop_, &QPushButton::clicked, this, &LauncherWindow::stop);
  connect(pause_, &QPushButton::clicked, this, &LauncherWindow::pause);
  connect(step_, &QPushButton::clicked, this, &LauncherWindow::step_once);
  connect(resume_, &QPushButton::clicked, this, &LauncherWindow::resume);
  connect(viewer_, &QPushButton::clicked, this, &LauncherWindow::add_viewer);
  run_layout->addLayout(buttons);
  status_label_ = new QLabel("not running", this);
  run_layout->addWidget(status_label_);

  auto* processes = new QSplitter(Qt::Vertical, this);
  process_list_ = new QTreeWidget(this);
  process_list_->setHeaderLabels({"process", "pid", "state"});
  process_list_->setRootIsDecorated(false);
  connect(process_list_, &QTreeWidget::currentItemChanged, this, &LauncherWindow::show_output);
  output_ = new QPlainTextEdit(this);
  output_->setReadOnly(true);
  output_->setFont(QFont("DejaVu Sans Mono", 9));
  output_->setMaximumBlockCount(5000);
  summary_ = new QPlainTextEdit(this);
  summary_->setReadOnly(true);
  summary_->setFont(QFont("DejaVu Sans Mono", 9));
  summary_->setPlaceholderText("The run's summary appears here when it ends.");
  processes->addWidget(process_list_);
  processes->addWidget(output_);
  processes->addWidget(summary_);
  run_layout->addWidget(processes, 1);
  split->addWidget(run_box);
  split->setSizes({540, 660});

  setCentralWidget(central);
  set_speed(1);
  show_status();
  resize(1200, 780);
}

bool LauncherWindow::open(const QString& config) {
  try {
    config_ = std::make_unique<RunConfig>(config.toStdString());
  } catch (const std::exception& e) {
    config_.reset();
    summary_->setPlainText(e.what());
    list_config();
    return false;
  }
  path_->setText(config);
  summary_->clear();
  list_config();
  return true;
}

void LauncherWindow::list_config() {
  agents_->setRowCount(0);
  behaviors_->clear();
  show_status();
  if (!config_) return;
  const WorldConfig& w = config_->world();
  for (std::size_t k = 0; k < config_->entries().size(); ++k) {
    const AgentEntry& e = config_->entries()[k];
    const AgentConfig& a = w.agents[e.first];
    const int row = agents_->rowCount();
    agents_->insertRow(row);
    auto* name = new QTableWidgetItem(QString::fromStdString(e.replicated ? e.name + "_0 ... " + e.name + "_" + std::to_string(e.count - 1) : e.name));
    name->setFlags(Qt::ItemIsEnabled | Qt::ItemIsUserCheckable);
    name->setCheckState(Qt::Checked);
    agents_->setItem(row, 0, name);
    if (e.replicated) {
      auto* count = new QSpinBox(this);
      count->setRange(1, static_cast<int>(e.count));
      count->setValue(static_cast<int>(e.count));
      count->setSuffix(" of " + QString::number(e.count));
      agents_->setCellWidget(row, 1, count);
    } else {
      agents_->setItem(row, 1, new QTableWidgetItem("1"));
    }
    agents_->setItem(row, 2, new QTableWidgetItem(QString::fromStdString(w.behaviors[a.behavior].name)));
    agents_->setItem(row, 3, new QTableWidgetItem(a.controller.empty() ? QString("(none)") : QString::fromStdString(a.controller)));
    agents_->setItem(row, 4, new QTableWidgetItem(a.process ? "in an agent process" : "in the server"));
    for (int c = 1; c < 5; ++c)
      if (QTableWidgetItem* item = agents_->item(row, c)) item->setFlags(Qt::ItemIsEnabled);
  }
  agents_->resizeColumnsToContents();
  for (const BehaviorConfig& b : w.behaviors) {
    QString dynamics = QString::fromStdString(b.dynamics_plugin);
    if (dynamics.isEmpty())
      for (std::size_t k = 0; k < b.states.size(); ++k)
        dynamics += QString("%1%2' = %3").arg(k ? "; " : "", QString::fromStdString(b.states[k]), QString::fromStdString(b.equations[k]));
    behaviors_->addTopLevelItem(new QTreeWidgetItem({QString::fromStdString(b.name), join(b.states), join(b.commands), dynamics}));
  }
  for (int c = 0; c < 3; ++c) behaviors_->resizeColumnToContents(c);
}

std::vector<std::size_t> LauncherWindow::chosen() const {
  std::vector<std::size_t> out;
  for (int row = 0; row < agents_->rowCount(); ++row) {
    std::size_t n = 0;
    if (agents_->item(row, 0)->checkState() == Qt::Checked) {
      const auto* count = qobject_cast<const QSpinBox*>(agents_->cellWidget(row, 1));
      n = count ? static_cast<std::size_t>(count->value()) : 1;
    }
    out.push_back(n);
  }
  return out;
}

void LauncherWindow::set_count(std::size_t entry, std::size_t count) {
  const int row = static_cast<int>(entry);
  agents_->item(row, 0)->setCheckState(count > 0 ? Qt::Checked : Qt::Unchecked);
  if (auto* spin = qobject_cast<QSpinBox*>(agents_->cellWidget(row, 1)); spin && count > 0) spin->setValue(static_cast<int>(count));
}

void LauncherWindow::set_speed(double speed) {
  const std::vector<double>& notches = speed_notches();
  int best = 0;
  for (int k = 0; k < static_cast<int>(notches.size()); ++k) {
    const auto distance = [&](double x) { return x <= 0 ? (speed <= 0 ? 0.0 : 1e9) : std::abs(std::log(x) - std::log(std::max(speed, 1e-9))); };
    if (distance(notches[static_cast<std::size_t>(k)]) < distance(notches[static_cast<std::size_t>(best)])) best = k;
  }
  speed_->setValue(best);
  speed_label_->setText(speed_name(this->speed()));
}

double LauncherWindow::speed() const { return speed_notches()[static_cast<std::size_t>(speed_->value())]; }
void LauncherWindow::set_duration(double seconds) { duration_->setValue(seconds); }
void LauncherWindow::set_start_paused(bool paused) { start_paused_->setChecked(paused); }

bool LauncherWindow::set_process_agents(const QString& placement) {
  const int k = placement_->findData(placement);
  if (k >= 0) placement_->setCurrentIndex(k);
  return k >= 0;
}
bool LauncherWindow::running() const { return server_ && !server_->done(); }

std::vector<const ChildProcess*> LauncherWindow::processes() const { return {children_.begin(), children_.end()}; }

ChildProcess* LauncherWindow::spawn(const QString& label, const QString& program, const QStringList& arguments) {
  auto* c = new ChildProcess(label, bin_ + "/" + program, arguments, this);
  children_.push_back(c);
  connect(c, &ChildProcess::output_added, this, [this, c](const QString& line) {
    const QTreeWidgetItem* item = process_list_->currentItem();
    if (item && item->data(0, Qt::UserRole).value<void*>() == c) output_->appendPlainText(line);
  });
  connect(c, &ChildProcess::ended, this, &LauncherWindow::refresh_processes);
  connect(c, &QProcess::started, this, &LauncherWindow::refresh_processes);
  c->start();
  refresh_processes();
  return c;
}

void LauncherWindow::start() {
  if (running() || !config_) return;
  // A new run: whatever is left of the last one goes.
  stop_all_now();
  for (ChildProcess* c : children_) c->deleteLater();
  children_.clear();
  server_ = nullptr;
  refresh_processes();
  std::string file;
  std::vector<bool> remote;
  try {
    file = config_->selection_file(chosen());
    const WorldConfig world = load_world_file(file);
    remote = process_agents(world, placement_->currentData().toString().toStdString());
    process_agents_.clear();
    for (std::size_t i = 0; i < world.agents.size(); ++i)
      if (remote[i]) process_agents_.push_back(QString::fromStdString(world.agents[i].name));
  } catch (const std::exception& e) {
    summary_->setPlainText(QString("cannot start: ") + e.what());
    return;
  }
  run_dir_ = std::make_unique<QTemporaryDir>();
  const QString dir = run_dir_->path();
  QStringList args = {QString::fromStdString(file),      "--port",  "0", "--port-file", dir + "/agents.port", "--observer-port", "0",
                      "--observer-port-file", dir + "/observers.port", "--stats", dir + "/stats.json",
                      "--rtf", QString::fromStdString(speed_text(speed()))};
  if (duration_->value() > 0) args << "--duration" << QString::number(duration_->value(), 'g', 12);
  if (start_paused_->isChecked()) args << "--paused";
  if (const QString placement = placement_->currentData().toString(); !placement.isEmpty()) args << "--process-agents" << placement;
  summary_->clear();
  status_.reset();
  agents_started_ = false;
  observer_port_ = 0;
  server_ = spawn("server", "ascari-server", args);
  connect(server_, &ChildProcess::ended, this, &LauncherWindow::server_ended);
  ports_timer_.start();
  show_status();
}

// The server writes its ports once it listens: then the control channel connects and the
// agent processes start.
void LauncherWindow::watch_ports() {
  if (!running()) return ports_timer_.stop();
  const QString dir = run_dir_->path();
  if (!observer_port_) {
    if (const QString port = read_port(dir + "/observers.port"); !port.isEmpty()) {
      observer_port_ = static_cast<quint16>(port.toUInt());
      control_.connect_to("127.0.0.1", observer_port_, QString());
      control_.send("status");
      status_timer_.start();
    }
  }
  if (!agents_started_) {
    if (const QString port = read_port(dir + "/agents.port"); !port.isEmpty()) {
      agents_started_ = true;
      for (const QString& name : process_agents_)
        spawn(name, "ascari-agent", {server_->arguments().front(), "--agent", name, "--server", "127.0.0.1:" + port});
    }
  }
  if (observer_port_ && agents_started_) ports_timer_.stop();
  show_status();
}

void LauncherWindow::server_ended() {
  ports_timer_.stop();
  status_timer_.stop();
  control_.close();
  reaper_.start();
  QString text = server_->state_text() + "\n";
  QFile stats(run_dir_->path() + "/stats.json");
  if (stats.open(QIODevice::ReadOnly)) {
    const QJsonObject j = QJsonDocument::fromJson(stats.readAll()).object();
    text += QString("%1 agents, %2 steps, %3 s simulated in %4 s wall: %5\u00d7 real time%6\n")
                .arg(j["agents"].toInt())
                .arg(j["steps"].toVariant().toULongLong())
                .arg(j["sim_time"].toDouble(), 0, 'f', 3)
                .arg(j["wall_time"].toDouble(), 0, 'f', 3)
                .arg(j["rtf"].toDouble(), 0, 'f', 2)
                .arg(j["interrupted"].toBool() ? ", interrupted" : "");
    if (j["messages_sent"].toDouble() > 0)
      text += QString("messages: %1 sent, %2 deliveries, %3 dropped\n")
                  .arg(j["messages_sent"].toVariant().toULongLong())
                  .arg(j["messages_delivered"].toVariant().toULongLong())
                  .arg(j["messages_dropped"].toVariant().toULongLong());
    if (j["failure"].isString()) text += "failure: " + j["failure"].toString() + "\n";
  }
  summary_->setPlainText(text);
  show_status();
  emit run_finished();
}

void LauncherWindow::stop() {
  if (running()) server_->terminate();  // SIGTERM: the server stops cleanly and tells its agents
  for (ChildProcess* c : children_)
    if (!c->done() && c->label().startsWith("viewer")) c->terminate();
  reaper_.start();
}

void LauncherWindow::pause() {
  if (running()) control_.send("pause");
}
void LauncherWindow::step_once() {
  if (running()) control_.send("step 1");
}
void LauncherWindow::resume() {
  if (running()) control_.send("resume");
}

void LauncherWindow::add_viewer() {
  if (!running() || !observer_port_) return;
  int n = 1;
  for (const ChildProcess* c : children_) n += c->label().startsWith("viewer") ? 1 : 0;
  spawn("viewer " + QString::number(n), "ascari-viewer", {"--server", "127.0.0.1:" + QString::number(observer_port_)});
}

void LauncherWindow::show_status() {
  const bool on = running();
  start_->setEnabled(!on && config_);
  for (QPushButton* b : {stop_, pause_, step_, resume_}) b->setEnabled(on);
  viewer_->setEnabled(on && observer_port_);
  if (!on) {
    status_label_->setText(server_ ? "not running (" + server_->state_text() + ")" : "not running");
  } else if (!status_) {
    status_label_->setText("starting: waiting for the server" + QString(process_agents_.empty() ? "" : " and its agent processes"));
  } else {
    status_label_->setText(QString("%1: step %2, t = %3 s, %4\u00d7 real time (asked %5), %6 viewer%7")
                               .arg(status_->state)
                               .arg(status_->step)
                               .arg(status_->time, 0, 'f', 3)
                               .arg(status_->rtf, 0, 'f', 2)
                               .arg(speed_name(status_->speed))
                               .arg(status_->observers)
                               .arg(status_->observers == 1 ? "" : "s"));
  }
}

void LauncherWindow::refresh_processes() {
  const QTreeWidgetItem* current = process_list_->currentItem();
  void* selected = current ? current->data(0, Qt::UserRole).value<void*>() : nullptr;
  process_list_->clear();
  for (ChildProcess* c : children_) {
    auto* item = new QTreeWidgetItem({c->label(), c->pid() ? QString::number(c->pid()) : QString(), c->state_text()});
    item->setData(0, Qt::UserRole, QVariant::fromValue(static_cast<void*>(c)));
    process_list_->addTopLevelItem(item);
    if (c == selected || (!selected && c == server_)) process_list_->setCurrentItem(item);
  }
  for (int col = 0; col < 3; ++col) process_list_->resizeColumnToContents(col);
  show_status();
}

void LauncherWindow::show_output() {
  output_->clear();
  const QTreeWidgetItem* item = process_list_->currentItem();
  if (!item) return;
  const auto* c = static_cast<const ChildProcess*>(item->data(0, Qt::UserRole).value<void*>());
  output_->appendPlainText("$ " + c->command_line());
  for (const QString& line : c->lines()) output_->appendPlainText(line);
}

void LauncherWindow::stop_all_now() {
  for (ChildProcess* c : children_)
    if (!c->done()) c->terminate();
  for (ChildProcess* c : children_)
    if (!c->done() && !c->waitForFinished(3000)) {
      c->kill();
      c->waitForFinished(1000);
    }
}

void LauncherWindow::closeEvent(QCloseEvent* event) {
  stop_all_now();
  event->accept();
}

}  // namespace ascari::gui

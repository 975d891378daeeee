// ascari-gui's window: open a config, see its agents and behaviours, choose which agents take
// part (and how many of a COUNT entry), how fast the run goes and where the control laws run;
// start and stop the server, its agent processes and any number of viewers; pause, single
// step and resume through the control channel; see each process's output and exit status,
// and the run's summary. Everything it does, it does by starting the programs a shell user
// runs (ascari-server, ascari-agent, ascari-viewer) with the flags shown in their output pane.
#pragma once

#include "child_process.hpp"
#include "control_client.hpp"
#include "run_config.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QMainWindow>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSlider>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTimer>
#include <QTreeWidget>

#include <memory>
#include <optional>
#include <vector>

namespace ascari::gui {

// The speeds of the slider's notches, slowest first; 0 is "max" (as fast as it goes).
const std::vector<double>& speed_notches();

class LauncherWindow : public QMainWindow {
  Q_OBJECT

public:
  // `bin`: the folder of ascari-server, ascari-agent and ascari-viewer.
  explicit LauncherWindow(QString bin, QWidget* parent = nullptr);
  ~LauncherWindow() override;

  // Loads a config and lists it; false, with the error in the summary pane, when it cannot.
  bool open(const QString& config);
  // The notch nearest to `speed` (0: max); sent to the server at once when a run goes on.
  void set_speed(double speed);
  double speed() const;
  void set_duration(double seconds);  // 0: the config's DURATION
  void set_start_paused(bool paused);
  // Where the control laws run: "" as the config says, "all" in agent processes, "none" in
  // the server (ascari-server --process-agents); false for anything else.
  bool set_process_agents(const QString& placement);
  // How many agents of entry `entry` take part (0: none).
  void set_count(std::size_t entry, std::size_t count);

  bool running() const;  // a server of ours is running
  const std::optional<RunStatus>& last_status() const { return status_; }
  std::vector<const ChildProcess*> processes() const;
  QString summary() const { return summary_->toPlainText(); }

public slots:
  void start();
  void stop();
  void pause();
  void step_once();
  void resume();
  void add_viewer();

signals:
  void run_finished();

protected:
  void closeEvent(QCloseEvent* event) override;

private:
  ChildProcess* spawn(const QString& label, const QString& program, const QStringList& arguments);
  void build();
  void list_config();
  void watch_ports();
  void server_ended();
  void show_status();
  void show_output();
  void refresh_processes();
  void stop_all_now();
  std::vector<std::size_t> chosen() const;

  QString bin_;
  std::unique_ptr<RunConfig> config_;
  std::unique_ptr<QTemporaryDir> run_dir_;
  std::vector<ChildProcess*> children_;  // every process started, the current run's and earlier ones
  ChildProcess* server_ = nullptr;
  std::vector<QString> process_agents_;  // of the current run
  bool agents_started_ = false;
  quint16 observer_port_ = 0;
  ControlClient control_;
  std::optional<RunStatus> status_;
  QTimer ports_timer_, status_timer_, reaper_;

  QLineEdit* path_;
  QTableWidget* agents_;
  QTreeWidget* behaviors_;
  QComboBox* placement_;
  QDoubleSpinBox* duration_;
  QSlider* speed_;
  QLabel* speed_label_;
  QCheckBox* start_paused_;
  QPushButton *start_, *stop_, *pause_, *step_, *resume_, *viewer_;
  QLabel* status_label_;
  QTreeWidget* process_list_;
  QPlainTextEdit* output_;
  QPlainTextEdit* summary_;
};

}  // namespace ascari::gui

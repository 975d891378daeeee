// One program the GUI started (server, agent process or viewer): its command line, what it
// wrote (standard output and error merged, the last lines kept) and how it ended. It gets
// SIGTERM when the GUI dies, whatever kills the GUI, so that no process is left behind.
#pragma once

#include <QProcess>
#include <QString>
#include <QStringList>

#include <sys/types.h>

#include <optional>

namespace ascari::gui {

class ChildProcess : public QProcess {
  Q_OBJECT

public:
  ChildProcess(QString label, const QString& program, const QStringList& arguments, QObject* parent = nullptr);

  const QString& label() const { return label_; }
  QString command_line() const;
  const QStringList& lines() const { return lines_; }
  // "running", "exited with status 0", "killed by a signal", "could not start: ..."
  QString state_text() const;
  bool done() const { return done_; }
  std::optional<int> exit_status() const { return exit_status_; }
  qint64 pid() const { return pid_; }

signals:
  void output_added(const QString& line);
  void ended();

protected:
  void setupChildProcess() override;

private:
  void take_output();

  QString label_;
  QStringList lines_;
  QString partial_;
  bool done_ = false;
  std::optional<int> exit_status_;
  QString failure_;
  qint64 pid_ = 0;
  pid_t parent_;
};

}  // namespace ascari::gui

#include "child_process.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

namespace ascari::gui {

namespace {
constexpr int kept_lines = 5000;
}

ChildProcess::ChildProcess(QString label, const QString& program, const QStringList& arguments, QObject* parent)
    : QProcess(parent), label_(std::move(label)), parent_(getpid()) {
  setProgram(program);
  setArguments(arguments);
  setProcessChannelMode(QProcess::MergedChannels);
  connect(this, &QProcess::started, this, [this] { pid_ = processId(); });
  connect(this, &QProcess::readyReadStandardOutput, this, &ChildProcess::take_output);
  connect(this, qOverload<int, QProcess::ExitStatus>(&QProcess::finished), this, [this](int code, QProcess::ExitStatus status) {
    take_output();
    if (!partial_.isEmpty()) {
      lines_ << partial_;
      emit output_added(partial_);
      partial_.clear();
    }
    done_ = true;
    if (status == QProcess::NormalExit) exit_status_ = code;
    else failure_ = "killed by a signal";
    emit ended();
  });
  connect(this, &QProcess::errorOccurred, this, [this](QProcess::ProcessError e) {
    if (e != QProcess::FailedToStart) return;
    done_ = true;
    failure_ = "could not start: " + errorString();
    emit ended();
  });
}

void ChildProcess::setupChildProcess() {
  // In the child, before exec: die with the GUI (and at once if it is gone already).
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != parent_) _exit(1);
}

QString ChildProcess::command_line() const { return (QStringList{program()} + arguments()).join(' '); }

QString ChildProcess::state_text() const {
  if (!done_) return state() == QProcess::NotRunning ? "starting" : "running";
  if (exit_status_) return "exited with status " + QString::number(*exit_status_);
  return failure_;
}

void ChildProcess::take_output() {
  partial_ += QString::fromLocal8Bit(readAllStandardOutput());
  int nl;
  while ((nl = partial_.indexOf('\n')) >= 0) {
    // The progress line rewrites itself with carriage returns: keep its last state.
    QString line = partial_.left(nl);
    line = line.mid(line.lastIndexOf('\r') + 1);
    partial_.remove(0, nl + 1);
    lines_ << line;
    if (lines_.size() > kept_lines) lines_.removeFirst();
    emit output_added(line);
  }
}

}  // namespace ascari::gui

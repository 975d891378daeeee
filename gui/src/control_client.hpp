// The control channel from a client's side (docs/protocol.md): one connection to a server's
// observer port, a command line out, one reply line back for each. Used by the GUI and by
// ascari-control.
#pragma once

#include <QObject>
#include <QStringList>
#include <QTcpSocket>

#include <cstdint>
#include <optional>

namespace ascari::gui {

struct RunStatus {
  std::uint64_t step = 0;
  double time = 0;
  QString state;     // running, paused or stopping
  double speed = 0;  // asked for; 0: as fast as possible
  double rtf = 0;    // measured over the last second
  int observers = 0;
};

// "ok step=12 time=0.012 state=running speed=max rtf=1.000 observers=0" -> its fields.
std::optional<RunStatus> parse_status(const QString& reply);

class ControlClient : public QObject {
  Q_OBJECT

public:
  explicit ControlClient(QObject* parent = nullptr);
  void connect_to(const QString& host, quint16 port, const QString& token);
  // Sent once connected, in order; each gets a reply.
  void send(const QString& command);
  void close();
  bool connected() const { return socket_.state() == QAbstractSocket::ConnectedState; }
  // Commands not answered yet.
  int waiting() const { return static_cast<int>(queued_.size() + sent_.size()); }

signals:
  // A reply: `ok` with the run's status, or `error` and why.
  void replied(const QString& command, bool ok, const QString& text);
  void status(const ascari::gui::RunStatus& status);
  void failed(const QString& why);

private:
  void flush();

  QTcpSocket socket_;
  QStringList queued_;
  QStringList sent_;  // in order, awaiting their replies
  QByteArray partial_;
};

}  // namespace ascari::gui

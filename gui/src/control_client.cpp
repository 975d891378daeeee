#include "control_client.hpp"

namespace ascari::gui {

std::optional<RunStatus> parse_status(const QString& reply) {
  const QStringList words = reply.split(' ', Qt::SkipEmptyParts);
  if (words.isEmpty() || words[0] != "ok") return std::nullopt;
  RunStatus s;
  bool step_seen = false;
  for (const QString& w : words.mid(1)) {
    const int eq = w.indexOf('=');
    if (eq < 0) continue;
    const QString key = w.left(eq), value = w.mid(eq + 1);
    if (key == "step") s.step = value.toULongLong(&step_seen);
    if (key == "time") s.time = value.toDouble();
    if (key == "state") s.state = value;
    if (key == "speed") s.speed = value == "max" ? 0 : value.toDouble();
    if (key == "rtf") s.rtf = value.toDouble();
    if (key == "observers") s.observers = value.toInt();
  }
  if (!step_seen) return std::nullopt;
  return s;
}

ControlClient::ControlClient(QObject* parent) : QObject(parent) {
  connect(&socket_, &QTcpSocket::connected, this, &ControlClient::flush);
  connect(&socket_, &QTcpSocket::readyRead, this, [this] {
    partial_ += socket_.readAll();
    int nl;
    while ((nl = partial_.indexOf('\n')) >= 0) {
      const QString line = QString::fromUtf8(partial_.left(nl)).trimmed();
      partial_.remove(0, nl + 1);
      const QString command = sent_.isEmpty() ? QString() : sent_.takeFirst();
      const bool ok = line.startsWith("ok");
      emit replied(command, ok, line.mid(line.indexOf(' ') + 1));
      if (const std::optional<RunStatus> s = parse_status(line)) emit status(*s);
    }
  });
  connect(&socket_, &QAbstractSocket::errorOccurred, this, [this](QAbstractSocket::SocketError) {
    sent_.clear();
    emit failed(socket_.errorString());
  });
}

void ControlClient::connect_to(const QString& host, quint16 port, const QString& token) {
  close();
  if (!token.isEmpty()) queued_.prepend("token " + token);
  socket_.connectToHost(host, port);
}

void ControlClient::send(const QString& command) {
  queued_ << command;
  flush();
}

void ControlClient::close() {
  socket_.abort();
  queued_.clear();
  sent_.clear();
  partial_.clear();
}

void ControlClient::flush() {
  if (!connected()) return;
  for (const QString& c : queued_) {
    socket_.write((c + "\n").toUtf8());
    sent_ << c;
  }
  queued_.clear();
}

}  // namespace ascari::gui

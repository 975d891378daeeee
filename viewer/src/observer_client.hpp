// A viewer's connection to a running server's observer port: says hello, then turns the
// frames it is sent into the Scene. Attaches at any time; when the server is not there (yet,
// or any more) it tries again every half second, so that a viewer may be started first and
// outlive a run.
#pragma once

#include "scene.hpp"

#include <QObject>
#include <QString>
#include <QTcpSocket>
#include <QTimer>

namespace ascari::viewer {

class ObserverClient : public QObject {
  Q_OBJECT

public:
  ObserverClient(Scene& scene, QString host, quint16 port, QString token, QObject* parent = nullptr);
  ~ObserverClient() override;
  void start();
  const QString& status() const { return status_; }
  QString address() const { return host_ + ":" + QString::number(port_); }

signals:
  void world_changed();
  void scene_changed();
  void status_changed(const QString& status);
  // The run is over (the server said so); the connection then closes.
  void ended(const QString& reason, bool failed);

private:
  void connect_now();
  void read();
  void lost(const QString& why);
  void set_status(const QString& status);

  Scene& scene_;
  QString host_;
  quint16 port_;
  QString token_;
  QTcpSocket socket_;
  QTimer retry_;
  observer::FrameSplitter frames_{observer::max_published_payload};
  observer::Snapshot snapshot_;  // decoded into, reused
  QString status_;
  bool ended_ = false;
  bool refused_ = false;
};

}  // namespace ascari::viewer

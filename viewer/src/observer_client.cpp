#include "observer_client.hpp"

#include <QCoreApplication>

namespace ascari::viewer {

ObserverClient::ObserverClient(Scene& scene, QString host, quint16 port, QString token, QObject* parent)
    : QObject(parent), scene_(scene), host_(std::move(host)), port_(port), token_(std::move(token)) {
  retry_.setSingleShot(true);
  retry_.setInterval(500);
  connect(&retry_, &QTimer::timeout, this, &ObserverClient::connect_now);
  connect(&socket_, &QTcpSocket::connected, this, [this] {
    socket_.setSocketOption(QAbstractSocket::LowDelayOption, 1);
    const observer::Hello hello{"ascari-viewer pid " + std::to_string(QCoreApplication::applicationPid()), token_.toStdString()};
    const std::vector<std::uint8_t> frame = observer::encode(observer::FrameType::hello, 0, hello);
    socket_.write(reinterpret_cast<const char*>(frame.data()), static_cast<qint64>(frame.size()));
    set_status("attached to " + address());
  });
  connect(&socket_, &QTcpSocket::readyRead, this, &ObserverClient::read);
  connect(&socket_, &QTcpSocket::disconnected, this, [this] { lost("the server closed the connection"); });
  connect(&socket_, &QAbstractSocket::errorOccurred, this, [this](QAbstractSocket::SocketError) {
    if (socket_.state() != QAbstractSocket::ConnectedState) lost(socket_.errorString());
  });
}

ObserverClient::~ObserverClient() {
  // Closing the socket signals `disconnected`, which must not reach a half-destroyed client.
  socket_.disconnect(this);
}

void ObserverClient::start() { connect_now(); }

void ObserverClient::connect_now() {
  frames_ = observer::FrameSplitter(observer::max_published_payload);
  ended_ = false;
  if (status_.isEmpty()) set_status("connecting to " + address());
  socket_.connectToHost(host_, port_);
}

void ObserverClient::lost(const QString& why) {
  if (retry_.isActive() || refused_) return;
  socket_.abort();
  if (!ended_) set_status("waiting for a server at " + address() + " (" + why + ")");
  retry_.start();
}

void ObserverClient::set_status(const QString& status) {
  status_ = status;
  emit status_changed(status_);
}

void ObserverClient::read() {
  const QByteArray bytes = socket_.readAll();
  try {
    frames_.append(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()), static_cast<std::size_t>(bytes.size())));
    bool world = false, changed = false;
    while (const auto frame = frames_.next()) {
      switch (frame->header.type) {
        case observer::FrameType::world: {
          observer::World w;
          wire::decode_payload(frame->payload, w);
          scene_.set_world(std::move(w));
          world = true;
          break;
        }
        case observer::FrameType::snapshot:
          if (!scene_.has_world()) throw observer::ProtocolError("a snapshot before the world");
          wire::decode_payload(frame->payload, snapshot_);
          scene_.update(snapshot_, frame->header.step, wall_seconds());
          changed = true;
          break;
        case observer::FrameType::drawings: {
          observer::DrawingSet d;
          wire::decode_payload(frame->payload, d);
          scene_.set_drawings(std::move(d));
          changed = true;
          break;
        }
        case observer::FrameType::refusal: {
          observer::Refusal r;
          wire::decode_payload(frame->payload, r);
          refused_ = true;  // asking again would not change the answer
          set_status("refused by " + address() + ": " + QString::fromStdString(r.reason));
          emit ended(QString::fromStdString(r.reason), true);
          break;
        }
        case observer::FrameType::end: {
          observer::End e;
          wire::decode_payload(frame->payload, e);
          ended_ = true;
          set_status("the run is over (" + QString::fromStdString(e.reason) + ")");
          emit ended(QString::fromStdString(e.reason), e.failed);
          break;
        }
        case observer::FrameType::hello: throw observer::ProtocolError("a server does not say hello");
      }
    }
    if (world) emit world_changed();
    if (changed) emit scene_changed();
  } catch (const observer::ProtocolError& e) {
    lost(QString("protocol error: ") + e.what());
  }
}

}  // namespace ascari::viewer

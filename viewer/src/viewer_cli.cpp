#include "viewer_cli.hpp"

#include "headless.hpp"
#include "observer_world.hpp"
#include "viewer_window.hpp"

#include <QApplication>
#include <QCommandLineParser>
#include <QTextStream>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <optional>

namespace ascari::viewer {

namespace {

class UsageError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct Target {
  QString file;
  std::optional<std::uint64_t> at_step;
  std::optional<double> at_time;
};

std::pair<QString, quint16> host_port(const QString& text) {
  const int colon = text.lastIndexOf(':');
  bool ok = false;
  const uint port = colon > 0 ? text.mid(colon + 1).toUInt(&ok) : 0;
  if (!ok || port == 0 || port > 65535) throw UsageError("--server: expected HOST:PORT, got '" + text.toStdString() + "'");
  return {text.left(colon), static_cast<quint16>(port)};
}

QSize view_size(const QString& text) {
  const QStringList parts = text.split('x');
  bool w_ok = false, h_ok = false;
  const int w = parts.size() == 2 ? parts[0].toInt(&w_ok) : 0, h = parts.size() == 2 ? parts[1].toInt(&h_ok) : 0;
  if (!w_ok || !h_ok || w < 16 || h < 16 || w > 8000 || h > 8000)
    throw UsageError("--size: expected WIDTHxHEIGHT in pixels, e.g. 1000x750, got '" + text.toStdString() + "'");
  return {w, h};
}

double number_from(const QString& flag, const QString& text, double low, bool low_allowed) {
  bool ok = false;
  const double x = text.toDouble(&ok);
  if (!ok || !std::isfinite(x) || x < low || (!low_allowed && x == low))
    throw UsageError(flag.toStdString() + ": expected a number " + (low_allowed ? ">= " : "> ") + QString::number(low).toStdString() +
                     ", got '" + text.toStdString() + "'");
  return x;
}

std::uint64_t whole_number(const QString& flag, const QString& text) {
  bool ok = false;
  const std::uint64_t n = text.toULongLong(&ok);
  if (!ok) throw UsageError(flag.toStdString() + ": expected a whole number >= 0, got '" + text.toStdString() + "'");
  return n;
}

void hide_layers(LayerSet& layers, const QString& list) {
  for (const QString& name : list.split(',', Qt::SkipEmptyParts)) {
    const std::optional<Layer> l = layer_named(name.toStdString());
    if (!l) {
      QStringList known;
      for (Layer k : all_layers) known << layer_name(k);
      throw UsageError("--hide: no layer '" + name.toStdString() + "' (layers: " + known.join(", ").toStdString() + ")");
    }
    layers.set(*l, false);
  }
}

std::optional<std::size_t> agent_named(const Scene& scene, const QString& name) {
  for (std::size_t i = 0; i < scene.world().agents.size(); ++i)
    if (scene.world().agents[i].name == name.toStdString()) return i;
  return std::nullopt;
}

void save(WorldView& view, const QString& file) {
  if (!view.image().save(file, "PNG")) throw std::runtime_error("cannot write the screenshot " + file.toStdString());
}

}  // namespace

int viewer_main(int argc, char** argv) {
  offscreen_for(argc, argv, {"--help", "-h", "--version", "-v", "--screenshot"});
  QApplication app(argc, argv);
  QApplication::setApplicationName("ascari-viewer");
  QApplication::setApplicationVersion(ASCARI_VERSION);
  QTextStream err(stderr);

  QCommandLineParser parser;
  parser.setApplicationDescription(
      "ASCARI 2D viewer: watches a running ascari-server (a passive observer, attached at any time), or plays a record "
      "file.\nLayers for --hide: grid, bounds, obstacles, trails, areas, links, messages, names, drawings, hud.");
  parser.addHelpOption();
  parser.addVersionOption();
  const QCommandLineOption server({"s", "server"}, "the server's observer port (default 127.0.0.1:7451)", "HOST:PORT", "127.0.0.1:7451");
  const QCommandLineOption token("token", "the server's --token (default: $ASCARI_TOKEN)", "T", qEnvironmentVariable("ASCARI_TOKEN"));
  const QCommandLineOption replay("replay", "play this record file (ascari-server --record) instead", "RECORD.csv");
  const QCommandLineOption config("config", "with --replay: the world the record comes from (behaviours, areas, parameters)", "CONFIG");
  const QCommandLineOption speed("speed", "with --replay: playing speed, simulated seconds per second (default 1)", "X", "1");
  const QCommandLineOption paused("paused", "with --replay: start paused");
  const QCommandLineOption screenshot("screenshot", "save the view as PNG and exit (at once, or see --at-step, --at-time)", "FILE");
  const QCommandLineOption at_step("at-step", "with --screenshot: at the first state of step N or later", "N");
  const QCommandLineOption at_time("at-time", "with --screenshot: at the first state of simulated time T or later", "T");
  const QCommandLineOption size("size", "size of the view for --screenshot, of the window otherwise", "WxH");
  const QCommandLineOption hide("hide", "layers to hide, e.g. grid,trails", "LAYER,...");
  const QCommandLineOption select("select", "select this agent (shows its state)", "NAME");
  const QCommandLineOption follow("follow", "select this agent and keep it in the middle", "NAME");
  const QCommandLineOption timeout("timeout", "with --screenshot of a live run: give up after S seconds (default 30)", "S", "30");
  parser.addOptions({server, token, replay, config, speed, paused, screenshot, at_step, at_time, size, hide, select, follow, timeout});

  Scene scene;
  ViewerWindow window(scene);
  WorldView& view = window.view();
  std::optional<Target> target;
  QString pick;
  try {
    if (!parser.parse(QApplication::arguments())) throw UsageError(parser.errorText().toStdString());
    if (parser.isSet("help")) parser.showHelp(0);
    if (parser.isSet("version")) parser.showVersion();
    if (!parser.positionalArguments().isEmpty())
      throw UsageError("unexpected argument '" + parser.positionalArguments().front().toStdString() + "'");
    if (parser.isSet(replay) && parser.isSet(server)) throw UsageError("--server and --replay exclude each other");
    for (const QCommandLineOption* o : {&config, &speed, &paused})
      if (parser.isSet(*o) && !parser.isSet(replay)) throw UsageError("--" + o->names().back().toStdString() + " goes with --replay");
    if (parser.isSet(screenshot)) {
      target = Target{parser.value(screenshot), {}, {}};
      if (parser.isSet(at_step)) target->at_step = whole_number("--at-step", parser.value(at_step));
      if (parser.isSet(at_time)) target->at_time = number_from("--at-time", parser.value(at_time), 0, true);
      if (target->at_step && target->at_time) throw UsageError("--at-step and --at-time exclude each other");
    } else if (parser.isSet(at_step) || parser.isSet(at_time)) {
      throw UsageError("--at-step and --at-time go with --screenshot");
    }
    if (parser.isSet(size)) (target ? static_cast<QWidget&>(view) : window).resize(view_size(parser.value(size)));
    else if (target) view.resize(1000, 750);
    hide_layers(view.options().layers, parser.value(hide));
    pick = parser.isSet(follow) ? parser.value(follow) : parser.value(select);
  } catch (const UsageError& e) {
    err << "ascari-viewer: " << e.what() << " (ascari-viewer --help lists the options)\n";
    return 2;
  }
  const bool follow_pick = parser.isSet(follow);
  const auto select_pick = [&] {
    if (pick.isEmpty()) return;
    const std::optional<std::size_t> i = agent_named(scene, pick);
    if (!i) throw std::runtime_error("the world has no agent '" + pick.toStdString() + "'");
    view.select(i);
    view.set_follow(follow_pick);
  };
  const auto due = [&] {
    if (!scene.has_state()) return false;
    if (target->at_step) return scene.step() >= *target->at_step;
    if (target->at_time) return scene.snapshot().time >= *target->at_time - 1e-9;
    return true;
  };

  try {
    if (parser.isSet(replay)) {
      const Record record = load_record(parser.value(replay).toStdString());
      std::optional<observer::World> described;
      if (parser.isSet(config)) {
        const WorldConfig world = load_world_file(parser.value(config).toStdString());
        described = describe_world(world, process_agents(world, ""));
      }
      ReplayPlayer player(scene, record, record_world(record, described ? &*described : nullptr));
      player.set_speed(number_from("--speed", parser.value(speed), 0, false));
      window.play(player);
      view.options().caption = "replay of " + parser.value(replay);
      select_pick();
      if (target) {
        if (target->at_step && scene.world().time_step <= 0) throw UsageError("--at-step needs --config (for the time step); or use --at-time");
        if (target->at_step) player.seek(player.frame_at(static_cast<double>(*target->at_step) * scene.world().time_step));
        if (target->at_time) player.seek(player.frame_at(*target->at_time));
        view.scene_changed();
        save(view, target->file);
        return 0;
      }
      window.show();
      if (!parser.isSet(paused)) player.play();
      return QApplication::exec();
    }

    const auto [host, port] = host_port(parser.value(server));
    ObserverClient client(scene, host, port, parser.value(token));
    window.watch(client);
    int status = 0;
    const auto fail = [&](const std::string& why) {
      err << "ascari-viewer: " << QString::fromStdString(why) << "\n";
      err.flush();
      status = 1;
      QApplication::quit();
    };
    QObject::connect(&client, &ObserverClient::world_changed, &view, [&] {
      try {
        select_pick();
      } catch (const std::exception& e) {
        fail(e.what());
      }
    });
    QTimer give_up;
    if (target) {
      QObject::connect(&client, &ObserverClient::scene_changed, &view, [&] {
        if (!due() || status != 0) return;
        try {
          save(view, target->file);
        } catch (const std::exception& e) {
          return fail(e.what());
        }
        QApplication::quit();
      });
      QObject::connect(&client, &ObserverClient::ended, &view, [&](const QString& reason, bool) {
        fail("the run ended (" + reason.toStdString() + ") at step " + std::to_string(scene.step()) + ", before the screenshot was due");
      });
      give_up.setSingleShot(true);
      QObject::connect(&give_up, &QTimer::timeout, &view, [&] {
        fail("no screenshot after " + parser.value(timeout).toStdString() + " s: " + client.status().toStdString());
      });
      give_up.start(static_cast<int>(number_from("--timeout", parser.value(timeout), 0, true) * 1000));
    } else {
      window.show();
    }
    client.start();
    const int code = QApplication::exec();
    return status != 0 ? status : code;
  } catch (const UsageError& e) {
    err << "ascari-viewer: " << e.what() << "\n";
    return 2;
  } catch (const ConfigError& e) {
    err << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "ascari-viewer: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace ascari::viewer

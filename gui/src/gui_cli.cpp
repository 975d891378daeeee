#include "gui_cli.hpp"

#include "headless.hpp"
#include "launcher_window.hpp"
#include "observer_control.hpp"

#include <QApplication>
#include <QCommandLineParser>
#include <QTextStream>

#include <optional>

namespace ascari::gui {

namespace {
std::optional<double> number_at_least(const QString& text, double low) {
  bool ok = false;
  const double x = text.toDouble(&ok);
  if (!ok || x < low) return std::nullopt;
  return x;
}
}  // namespace

int gui_main(int argc, char** argv) {
  viewer::offscreen_for(argc, argv, {"--help", "-h", "--version", "-v", "--screenshot"});
  QApplication app(argc, argv);
  QApplication::setApplicationName("ascari-gui");
  QApplication::setApplicationVersion(ASCARI_VERSION);
  QTextStream err(stderr);
  QCommandLineParser parser;
  parser.setApplicationDescription("ASCARI launcher: open a world config, choose its agents and speed, start the server, "
                                   "its agent processes and viewers, and pause, step or resume the run.");
  parser.addHelpOption();
  parser.addVersionOption();
  parser.addPositionalArgument("CONFIG", "the world config to open");
  const QCommandLineOption start("start", "start the run at once");
  const QCommandLineOption speed("speed", "real-time factor: a number or max (default 1)", "X", "1");
  const QCommandLineOption duration("duration", "simulated seconds (default: the config's DURATION)", "S");
  const QCommandLineOption paused("paused", "start the run paused");
  const QCommandLineOption placement("process-agents", "all: every control law in an agent process; none: all in the server",
                                     "all|none");
  const QCommandLineOption viewers("viewers", "with --start: open N viewers once the run is up", "N", "0");
  const QCommandLineOption screenshot("screenshot", "with --start: save the window as PNG when the run is over, then quit", "FILE");
  parser.addOptions({start, speed, duration, paused, placement, viewers, screenshot});
  parser.process(app);

  const std::optional<double> rtf = parse_speed(parser.value(speed).toStdString());
  const std::optional<double> seconds = parser.isSet(duration) ? number_at_least(parser.value(duration), 0) : 0.0;
  const std::optional<double> viewer_count = number_at_least(parser.value(viewers), 0);
  const QStringList configs = parser.positionalArguments();
  QString usage;
  if (!rtf) usage = "--speed: expected a positive number or 'max', got '" + parser.value(speed) + "'";
  if (!seconds) usage = "--duration: expected a number of seconds >= 0, got '" + parser.value(duration) + "'";
  if (!viewer_count) usage = "--viewers: expected a number >= 0, got '" + parser.value(viewers) + "'";
  if (configs.size() > 1) usage = "one CONFIG at most";
  if ((parser.isSet(start) || parser.isSet(screenshot)) && configs.isEmpty()) usage = "--start needs a CONFIG";
  if (parser.isSet(screenshot) && !parser.isSet(start)) usage = "--screenshot goes with --start";
  if (!usage.isEmpty()) {
    err << "ascari-gui: " << usage << "\n";
    return 2;
  }

  LauncherWindow window(QApplication::applicationDirPath());
  window.set_speed(*rtf);
  window.set_duration(*seconds);
  window.set_start_paused(parser.isSet(paused));
  if (parser.isSet(placement) && (parser.value(placement).isEmpty() || !window.set_process_agents(parser.value(placement)))) {
    err << "ascari-gui: --process-agents: expected all or none, got '" << parser.value(placement) << "'\n";
    return 2;
  }
  if (!configs.isEmpty() && !window.open(configs.front()) && parser.isSet(start)) {
    err << window.summary() << "\n";
    return 2;
  }
  window.show();
  int status = 0;
  if (parser.isSet(start)) {
    window.start();
    if (!window.running()) {
      err << window.summary() << "\n";
      return 1;
    }
    // Viewers once the observer port is known, which is soon after the start.
    auto* wait = new QTimer(&window);
    QObject::connect(wait, &QTimer::timeout, &window, [&window, wait, n = static_cast<int>(*viewer_count)]() mutable {
      if (!window.running() || n == 0) return wait->stop();
      const std::size_t before = window.processes().size();
      window.add_viewer();
      if (window.processes().size() > before) --n;
    });
    wait->start(50);
    if (parser.isSet(screenshot))
      QObject::connect(&window, &LauncherWindow::run_finished, &window, [&] {
        // Let the last output lines and exit statuses show before the picture is taken.
        QTimer::singleShot(800, &window, [&] {
          if (!window.grab().save(parser.value(screenshot), "PNG")) {
            err << "ascari-gui: cannot write " << parser.value(screenshot) << "\n";
            status = 1;
          }
          window.close();
        });
      });
  }
  const int code = QApplication::exec();
  return status ? status : code;
}

int control_main(int argc, char** argv) {
  QCoreApplication app(argc, argv);
  QCoreApplication::setApplicationName("ascari-control");
  QCoreApplication::setApplicationVersion(ASCARI_VERSION);
  QTextStream out(stdout), err(stderr);
  QCommandLineParser parser;
  parser.setApplicationDescription(
      "Sends one command to a running ascari-server's control channel (its observer port) and prints the reply.\n"
      "Commands: status, pause, resume, step [N], speed X|max, stop. Exit status: 0 ok, 1 refused or no server, 2 usage.");
  parser.addHelpOption();
  parser.addVersionOption();
  parser.addPositionalArgument("COMMAND", "the command and its argument, e.g. step 10");
  const QCommandLineOption server({"s", "server"}, "the server's observer port (default 127.0.0.1:7451)", "HOST:PORT", "127.0.0.1:7451");
  const QCommandLineOption token("token", "the server's --token (default: $ASCARI_TOKEN)", "T", qEnvironmentVariable("ASCARI_TOKEN"));
  const QCommandLineOption timeout("timeout", "seconds to wait for the reply (default 5)", "S", "5");
  parser.addOptions({server, token, timeout});
  parser.process(app);
  const QString command = parser.positionalArguments().join(' ');
  const QString address = parser.value(server);
  const int colon = address.lastIndexOf(':');
  bool port_ok = false;
  const uint port = colon > 0 ? address.mid(colon + 1).toUInt(&port_ok) : 0;
  const std::optional<double> seconds = number_at_least(parser.value(timeout), 0);
  if (command.isEmpty() || !port_ok || port == 0 || port > 65535 || !seconds) {
    err << "ascari-control: " << (command.isEmpty() ? "no command given" : !seconds ? "--timeout: expected seconds" : "--server: expected HOST:PORT")
        << "\n";
    return 2;
  }

  ControlClient client;
  int status = 1;
  QObject::connect(&client, &ControlClient::replied, &app, [&](const QString& sent, bool ok, const QString& text) {
    if (sent != command) return;  // the token's reply
    (ok ? out : err) << (ok ? "ok " : "error ") << text << "\n" << Qt::flush;
    status = ok ? 0 : 1;
    QCoreApplication::quit();
  });
  QObject::connect(&client, &ControlClient::failed, &app, [&](const QString& why) {
    err << "ascari-control: " << address << ": " << why << "\n";
    QCoreApplication::quit();
  });
  QTimer::singleShot(static_cast<int>(*seconds * 1000), &app, [&] {
    err << "ascari-control: no reply from " << address << " within " << parser.value(timeout) << " s\n";
    QCoreApplication::quit();
  });
  client.connect_to(address.left(colon), static_cast<quint16>(port), parser.value(token));
  client.send(command);
  QCoreApplication::exec();
  return status;
}

}  // namespace ascari::gui

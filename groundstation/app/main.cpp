// pingpose-gs [--connect HOST:PORT] [--key FILE] [--replay FILE [--seek S] [--play]]
//             [--record] [--window-size WxH] [--screenshot FILE --screenshot-after S]
#include <QApplication>
#include <QCommandLineParser>
#include <QTimer>
#include <cstdio>

#include "main_window.hpp"
#include "plots_view.hpp"

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setOrganizationName("pingpose");
  QApplication::setApplicationName("pingpose-gs");
  QCommandLineParser parser;
  parser.setApplicationDescription(
      "pingpose ground station: the operator's window for flight tests");
  parser.addHelpOption();
  QCommandLineOption connect_opt("connect", "Connect to the agent at HOST:PORT at start.",
                                 "HOST:PORT");
  QCommandLineOption key_opt("key",
                             "Link key file (default: the remembered one, else "
                             "$XDG_CONFIG_HOME/pingpose/link.key).",
                             "FILE");
  QCommandLineOption shot_opt("screenshot", "Save a PNG of the main window and quit.", "FILE");
  QCommandLineOption after_opt("screenshot-after", "Seconds before the screenshot (default 5).",
                               "S", "5");
  QCommandLineOption replay_opt("replay", "Open a recorded session for replay.", "FILE");
  QCommandLineOption seek_opt("seek", "Replay: start S seconds into the session.", "S", "0");
  QCommandLineOption play_opt("play", "Replay: start playing.");
  QCommandLineOption record_opt("record", "Record the session from the start.");
  QCommandLineOption size_opt("window-size", "Window size in pixels (default 1600x1000).", "WxH");
  parser.addOptions({connect_opt, key_opt, replay_opt, seek_opt, play_opt, record_opt, size_opt,
                     shot_opt, after_opt});
  parser.process(app);

  pingpose::gs::ui::MainWindowOptions options;
  options.address = parser.value(connect_opt);
  options.key_path = parser.value(key_opt);
  options.connect = parser.isSet(connect_opt);
  options.record = parser.isSet(record_opt);
  pingpose::gs::ui::MainWindow window(options);
  if (parser.isSet(size_opt)) {
    const QStringList wh = parser.value(size_opt).split('x');
    bool ok_w = false, ok_h = false;
    const int w = wh.size() == 2 ? wh[0].toInt(&ok_w) : 0;
    const int h = wh.size() == 2 ? wh[1].toInt(&ok_h) : 0;
    if (!ok_w || !ok_h || w < 200 || h < 200) {
      std::fprintf(stderr, "pingpose-gs: --window-size takes WxH, e.g. 1280x720\n");
      return 2;
    }
    window.resize(w, h);
  }
  window.show();
  if (parser.isSet(replay_opt)) {
    if (!window.openSession(parser.value(replay_opt))) {
      std::fprintf(stderr, "pingpose-gs: cannot open %s\n", qPrintable(parser.value(replay_opt)));
      return 1;
    }
    bool ok = false;
    const double seek_s = parser.value(seek_opt).toDouble(&ok);
    if (!ok || seek_s < 0) {
      std::fprintf(stderr, "pingpose-gs: --seek takes seconds >= 0\n");
      return 2;
    }
    auto* replay = window.replay();
    replay->seek(replay->startUs() + static_cast<std::uint64_t>(seek_s * 1e6));
    if (parser.isSet(play_opt)) replay->play();
    window.onFrame();
  }

  if (parser.isSet(shot_opt)) {
    bool ok = false;
    const double after_s = parser.value(after_opt).toDouble(&ok);
    if (!ok || after_s < 0) {
      std::fprintf(stderr, "pingpose-gs: --screenshot-after takes seconds >= 0\n");
      return 2;
    }
    const QString file = parser.value(shot_opt);
    QTimer::singleShot(static_cast<int>(after_s * 1000), &window, [&window, file] {
      window.onFrame();
      window.plots()->replotNow();
      const bool saved = window.grab().save(file, "PNG");
      if (!saved) std::fprintf(stderr, "pingpose-gs: cannot write %s\n", qPrintable(file));
      QApplication::exit(saved ? 0 : 1);
    });
  }
  return app.exec();
}

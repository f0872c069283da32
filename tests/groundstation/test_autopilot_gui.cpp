// pingpose-gs with a vehicle that has an autopilot, end to end: the real agent flies the
// simulated PX4 behind real UDP (vehicle.type mavlink, sim.autopilot.type px4) in real
// time; the window shows the autopilot panel through the hand-over, the flight and the
// landing, the vehicle's events in the event log, and a stale panel once the agent is gone.
// Offscreen. PINGPOSE_GS_AUTOPILOT_SCREENSHOT=FILE saves the window while hovering
// (docs/img/groundstation-autopilot.png) and the panel alone beside it (FILE-panel.png).
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include <QDockWidget>
#include <QElapsedTimer>
#include <QLabel>
#include <QProcess>
#include <QPushButton>
#include <QStandardPaths>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QtTest>

#include "autopilot_view.hpp"
#include "main_window.hpp"
#include "pingpose/protocol/auth.hpp"
#include "plots_view.hpp"

using namespace pingpose;
using namespace pingpose::gs;

class AutopilotGuiTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase();
  void handOverFlightAndLandingWithAPx4();
  void cleanupTestCase();

 private:
  template <class T>
  T* child(QWidget& w, const char* name) {
    T* c = w.findChild<T*>(name);
    if (!c) qFatal("no widget %s", name);
    return c;
  }
  QString value(ui::MainWindow& w, const char* key) {
    QLabel* l = w.autopilot()->valueLabel(key);
    return l ? l->text() : QString();
  }
  QString flightState(ui::MainWindow& w) { return child<QLabel>(w, "flightStateLabel")->text(); }
  // Rows of the event log whose severity column starts with "vehicle".
  QStringList vehicleEvents(ui::MainWindow& w) {
    auto* t = child<QTableWidget>(w, "eventLog");
    QStringList out;
    for (int r = 0; r < t->rowCount(); ++r)
      if (t->item(r, 1)->text().startsWith("vehicle ")) out << t->item(r, 2)->text();
    return out;
  }

  QTemporaryDir dir_;
  QString key_path_;
  quint16 port_ = 0;
  QProcess agent_;
};

void AutopilotGuiTest::initTestCase() {
  QStandardPaths::setTestModeEnabled(true);  // QSettings away from the user's
  QVERIFY(dir_.isValid());
  key_path_ = dir_.filePath("link.key");
  auto key = protocol::loadOrCreateKeyFile(key_path_.toStdString());  // mode 0600
  QVERIFY2(key.ok(), key.error().c_str());
  {
    // A free port: bind to 0, read it, release it.
    boost::asio::io_context io;
    boost::asio::ip::udp::socket probe(
        io, boost::asio::ip::udp::endpoint(boost::asio::ip::make_address("127.0.0.1"), 0));
    port_ = probe.local_endpoint().port();
  }
  agent_.setProcessChannelMode(QProcess::MergedChannels);
  agent_.start(PINGPOSE_AGENT_BIN,
               {"--sim", "--realtime", "--no-log", "--listen", QString("127.0.0.1:%1").arg(port_),
                "--key", key_path_, "--set", "vehicle=mavlink", "--set",
                "vehicle.mavlink.url=udp-listen:127.0.0.1:0", "--set", "sim.autopilot.type=px4"});
  QVERIFY2(agent_.waitForStarted(10000), "pingpose-agent did not start");
  QByteArray output;
  QElapsedTimer timer;
  timer.start();
  while (!output.contains("link on") && timer.elapsed() < 20000 &&
         agent_.state() == QProcess::Running) {
    agent_.waitForReadyRead(200);
    output += agent_.readAll();
  }
  QVERIFY2(output.contains("link on"),
           qPrintable("pingpose-agent did not open its link:\n" + QString::fromUtf8(output)));
}

void AutopilotGuiTest::cleanupTestCase() {
  if (agent_.state() != QProcess::NotRunning) {
    agent_.kill();
    agent_.waitForFinished(5000);
  }
}

void AutopilotGuiTest::handOverFlightAndLandingWithAPx4() {
  ui::MainWindowOptions options;
  options.address = QString("127.0.0.1:%1").arg(port_);
  options.key_path = key_path_;
  options.connect = true;
  ui::MainWindow w(options);
  w.setConfirmFunction([](const QString&, const QString&) { return true; });
  w.resize(1600, 1000);
  w.show();
  auto* dock = child<QDockWidget>(w, "autopilotDock");
  auto* headline = child<QLabel>(*w.autopilot(), "autopilotHeadline");
  auto* status_label = child<QLabel>(w, "autopilotLabel");

  // Connected: the autopilot's status arrives within a second, its panel appears.
  QTRY_VERIFY_WITH_TIMEOUT(w.session().link().state == LinkStatus::State::kConnected, 15000);
  QTRY_VERIFY_WITH_TIMEOUT(dock->isVisible(), 5000);
  QTRY_COMPARE_WITH_TIMEOUT(value(w, "link"), QString("up"), 5000);
  QCOMPARE(value(w, "autopilot"), QString("PX4"));
  QCOMPARE(value(w, "armed"), QString("disarmed"));
  QCOMPARE(value(w, "phase"), QString("idle"));
  QVERIFY2(value(w, "transport").startsWith("udp-listen:127.0.0.1:"),
           qPrintable(value(w, "transport")));
  // From the autopilot's EXTENDED_SYS_STATE and SYS_STATUS, which follow its HEARTBEAT.
  QTRY_COMPARE_WITH_TIMEOUT(value(w, "landed"), QString("on the ground"), 3000);
  QTRY_VERIFY2_WITH_TIMEOUT(value(w, "battery").endsWith("%"), qPrintable(value(w, "battery")),
                            3000);
  QTRY_VERIFY_WITH_TIMEOUT(status_label->isVisible(), 2000);
  QVERIFY2(status_label->text().startsWith("PX4 "), qPrintable(status_label->text()));

  // Arm: the agent streams set-points, asks for OFFBOARD and arms the autopilot.
  QTest::mouseClick(child<QPushButton>(w, "armButton"), Qt::LeftButton);
  QTRY_COMPARE_WITH_TIMEOUT(value(w, "phase"), QString("engaged"), 20000);
  QCOMPARE(value(w, "armed"), QString("ARMED"));
  QVERIFY2(value(w, "mode").startsWith("OFFBOARD"), qPrintable(value(w, "mode")));
  QCOMPARE(headline->text().left(18), QString("PX4 OFFBOARD ARMED"));
  QVERIFY(headline->styleSheet().contains(ui::panelLevelBackground(PanelLevel::kGood)));
  QTRY_VERIFY_WITH_TIMEOUT(vehicleEvents(w).filter("vehicle: autopilot: mode OFFBOARD").size() == 1,
                           3000);

  QTest::mouseClick(child<QPushButton>(w, "takeOffButton"), Qt::LeftButton);
  QTRY_COMPARE_WITH_TIMEOUT(flightState(w), QString("HOVERING"), 30000);
  QTRY_COMPARE_WITH_TIMEOUT(value(w, "landed"), QString("in the air"), 5000);
  QTRY_COMPARE_WITH_TIMEOUT(value(w, "system"), QString("active"), 3000);

  const QByteArray shot = qgetenv("PINGPOSE_GS_AUTOPILOT_SCREENSHOT");
  QTest::qWait(shot.isEmpty() ? 2000 : 12000);  // some hover in the plots
  const QString window_png = shot.isEmpty() ? dir_.filePath("window.png") : QString(shot);
  QString panel_png = window_png;
  panel_png.replace(QRegularExpression("\\.png$"), "");
  panel_png += "-panel.png";
  w.plots()->replotNow();
  QVERIFY(w.grab().save(window_png, "PNG"));
  const QImage panel = dock->grab().toImage();
  QVERIFY(panel.save(panel_png, "PNG"));
  // The headline's green is in the panel's picture, left of the text.
  const QColor green(ui::panelLevelBackground(PanelLevel::kGood));
  const QPoint at = headline->mapTo(dock, QPoint(4, headline->height() / 2));
  QCOMPARE(panel.pixelColor(at * panel.devicePixelRatio()), green);

  QTest::mouseClick(child<QPushButton>(w, "landButton"), Qt::LeftButton);
  QTRY_COMPARE_WITH_TIMEOUT(flightState(w), QString("LANDED"), 30000);
  QTRY_COMPARE_WITH_TIMEOUT(value(w, "armed"), QString("disarmed"), 10000);
  QTRY_COMPARE_WITH_TIMEOUT(value(w, "phase"), QString("idle"), 5000);

  // The agent is gone: what the panel shows is stale, and it says so.
  agent_.kill();
  QVERIFY(agent_.waitForFinished(5000));
  QTRY_COMPARE_WITH_TIMEOUT(headline->text(), QString("AUTOPILOT STALE"), 3000);
  QCOMPARE(value(w, "link"), QString("unknown: the link to the agent is lost"));
  QVERIFY(headline->styleSheet().contains(ui::panelLevelBackground(PanelLevel::kBad)));
}

QTEST_MAIN(AutopilotGuiTest)
#include "test_autopilot_gui.moc"

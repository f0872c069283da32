// pingpose-gs end to end: the real agent flies the simulator in real time; the test drives
// the window as an operator would (buttons, confirmations, gains, shortcut) and waits on
// conditions with QTRY_*_WITH_TIMEOUT, never fixed sleeps. Runs offscreen.
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QLabel>
#include <QProcess>
#include <QPushButton>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>

#include "camera_view.hpp"
#include "gains_panel.hpp"
#include "main_window.hpp"
#include "params_panel.hpp"
#include "pingpose/protocol/auth.hpp"
#include "plots_view.hpp"
#include "stats_panel.hpp"
#include "trajectory_view.hpp"

using namespace pingpose;
using namespace pingpose::gs;

class GuiTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase();
  void flightWithTheAgent();
  void cleanupTestCase();

 private:
  template <class T>
  T* child(ui::MainWindow& w, const char* name) {
    T* c = w.findChild<T*>(name);
    if (!c) qFatal("no widget %s", name);
    return c;
  }
  QString flightState(ui::MainWindow& w) { return child<QLabel>(w, "flightStateLabel")->text(); }

  QTemporaryDir dir_;
  QString key_path_;
  quint16 port_ = 0;
  QProcess agent_;
};

void GuiTest::initTestCase() {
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
  agent_.start(PINGPOSE_AGENT_BIN, {"--sim", "--realtime", "--listen",
                                    QString("127.0.0.1:%1").arg(port_), "--key", key_path_});
  QVERIFY2(agent_.waitForStarted(10000), "pingpose-agent did not start");
  // The agent says when its link is up; if it exits instead, show why.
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

void GuiTest::cleanupTestCase() {
  if (agent_.state() != QProcess::NotRunning) {
    agent_.kill();
    agent_.waitForFinished(5000);
  }
}

void GuiTest::flightWithTheAgent() {
  ui::MainWindowOptions options;
  options.address = QString("127.0.0.1:%1").arg(port_);
  options.key_path = key_path_;
  options.connect = true;
  ui::MainWindow w(options);
  QStringList prompts;
  bool answer = false;
  w.setConfirmFunction([&](const QString& title, const QString&) {
    prompts << title;
    return answer;
  });
  w.show();

  QTRY_VERIFY_WITH_TIMEOUT(w.session().link().state == LinkStatus::State::kConnected, 15000);
  QTRY_VERIFY_WITH_TIMEOUT(w.session().store().size() > 60, 10000);
  QTRY_COMPARE_WITH_TIMEOUT(flightState(w), QString("IDLE"), 5000);
  QVERIFY(w.session().store().hasTruth());
  QTRY_VERIFY_WITH_TIMEOUT(child<QLabel>(w, "linkStateLabel")->text().startsWith("connected"),
                           3000);
  // The agent's configuration arrives and fills the gains.
  QTRY_VERIFY_WITH_TIMEOUT(w.gains()->hasAgentGains(), 10000);

  // A rejected command shows its reason: a setpoint outside the flight volume.
  child<QDoubleSpinBox>(w, "setpointZ")->setValue(7.5);
  QTest::mouseClick(child<QPushButton>(w, "setpointButton"), Qt::LeftButton);
  QLabel* sp_status = child<QLabel>(w, "status_set_setpoint");
  QTRY_VERIFY_WITH_TIMEOUT(sp_status->text().startsWith("rejected"), 5000);
  QVERIFY2(sp_status->text().contains("z_m"), qPrintable(sp_status->text()));

  // Arming asks first; declining sends nothing.
  answer = false;
  QTest::mouseClick(child<QPushButton>(w, "armButton"), Qt::LeftButton);
  QCOMPARE(prompts, QStringList{"Arm"});
  QVERIFY(w.session().commands().latest(protocol::CommandKind::kArm) == nullptr);
  answer = true;
  QTest::mouseClick(child<QPushButton>(w, "armButton"), Qt::LeftButton);
  QTRY_COMPARE_WITH_TIMEOUT(flightState(w), QString("ARMED"), 5000);

  QTest::mouseClick(child<QPushButton>(w, "takeOffButton"), Qt::LeftButton);
  QCOMPARE(prompts.last(), QString("Take-off"));
  QLabel* take_off_status = child<QLabel>(w, "status_take_off");
  QTRY_VERIFY2_WITH_TIMEOUT(take_off_status->text().startsWith("in progress") ||
                                take_off_status->text().startsWith("done"),
                            qPrintable(take_off_status->text()), 5000);
  QTRY_COMPARE_WITH_TIMEOUT(flightState(w), QString("HOVERING"), 30000);

  // The plots fill: the position tab's x plot has setpoint, estimate and truth data.
  w.plots()->showTab(0);
  QTRY_VERIFY_WITH_TIMEOUT(w.plots()->pointCount(0, 2) > 100, 5000);
  QVERIFY(w.plots()->pointCount(0, 1) > 100);
  QVERIFY(w.plots()->pointCount(0, 0) > 100);
  QTRY_VERIFY_WITH_TIMEOUT(w.trajectory()->trailPoints() > 100, 5000);
  // The thumbnail arrives, with the pattern reprojected from a valid pose.
  QTRY_VERIFY_WITH_TIMEOUT(w.camera()->hasImage() && w.camera()->overlay().reprojected_valid &&
                               w.camera()->overlay().measured_valid,
                           10000);

  // A gain change is acked.
  const double kp = w.gains()->appliedGains()[protocol::Axis::kThrust].kp;
  QVERIFY(kp > 0);
  auto* kp_field = child<QDoubleSpinBox>(w, "gain_thrust_0");
  kp_field->setValue(kp * 1.1);
  QTest::mouseClick(child<QPushButton>(w, "applyGains_thrust"), Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(child<QLabel>(w, "gainStatus_thrust")->text().startsWith("accepted"),
                           5000);
  // (The agent's value is the float the link carried; it comes back with the next get_config,
  // fetched because the agent's configuration version moved.)
  QVERIFY(std::abs(w.gains()->appliedGains()[protocol::Axis::kThrust].kp - kp * 1.1) < 1e-5);
  QTRY_VERIFY_WITH_TIMEOUT(w.session().link().config_version.value_or(0) >= 1, 5000);
  QTRY_VERIFY_WITH_TIMEOUT(
      child<QLabel>(w, "gainsMessage")->text().contains("configuration version"), 5000);
  QCOMPARE(w.gains()->markedCount(), 0);
  // The parameter manager has the agent's schema and its configuration, the new kp included;
  // a live edit there is sent, and its mark goes when the agent's configuration has it.
  QTRY_VERIFY_WITH_TIMEOUT(w.params()->model().hasSchema(), 5000);
  QVERIFY(w.params()->model().size() > 150);
  const auto thrust_kp = w.params()->model().indexOf("control.thrust.kp");
  QVERIFY(thrust_kp);
  QTRY_VERIFY_WITH_TIMEOUT(
      std::abs(std::strtod(w.params()->model().agentValue(*thrust_kp).c_str(), nullptr) -
               kp * 1.1) < 1e-5,
      5000);
  QVERIFY(!w.params()->editValue("control.roll.ki", "0.45"));
  QVERIFY(w.params()->applyLive());
  QTRY_VERIFY_WITH_TIMEOUT(w.params()->model().edits().empty(), 5000);
  QTRY_COMPARE_WITH_TIMEOUT(w.gains()->appliedGains()[protocol::Axis::kRoll].ki, 0.45f * 1.0, 5000);
  // The visible region is shaded at the hover's set-point, from the agent's configuration.
  QVERIFY(w.envelope().has_value());
  QTRY_VERIFY_WITH_TIMEOUT(w.trajectory()->topGrid() != nullptr, 5000);
  QVERIFY(w.trajectory()->topGrid()->marginAt(1.6, 0.0) >= w.envelope()->config.margin_px);

  // Statistics over the hover so far.
  QTRY_VERIFY_WITH_TIMEOUT(
      (w.stats()->refresh(w.session().store()), w.stats()->lastStats().samples > 60), 10000);
  QVERIFY(w.stats()->lastStats().against_truth);

  QTest::mouseClick(child<QPushButton>(w, "landButton"), Qt::LeftButton);
  QTRY_COMPARE_WITH_TIMEOUT(flightState(w), QString("LANDED"), 30000);

  // The emergency stop shortcut works from anywhere in the window and is acked; the state
  // latches until Reset.
  QTest::keyClick(&w, Qt::Key_F12);
  QTRY_VERIFY_WITH_TIMEOUT(
      w.session().commands().latest(protocol::CommandKind::kEmergencyStop) != nullptr &&
          w.session().commands().latest(protocol::CommandKind::kEmergencyStop)->phase ==
              CommandPhase::kAccepted,
      5000);
  QTRY_VERIFY_WITH_TIMEOUT(flightState(w).contains("EMERGENCY STOPPED"), 5000);
  QVERIFY(flightState(w).contains("latched: send Reset"));
  QPushButton* reset = child<QPushButton>(w, "resetButton");
  QTRY_VERIFY_WITH_TIMEOUT(reset->isEnabled(), 2000);
  QTest::mouseClick(reset, Qt::LeftButton);
  QTRY_VERIFY2_WITH_TIMEOUT(child<QLabel>(w, "status_reset")->text().startsWith("accepted") ||
                                child<QLabel>(w, "status_reset")->text().startsWith("done"),
                            qPrintable(child<QLabel>(w, "status_reset")->text()), 5000);
  QTRY_COMPARE_WITH_TIMEOUT(flightState(w), QString("IDLE"), 5000);

  // Link loss shows in the status bar within 3 s.
  agent_.kill();
  QVERIFY(agent_.waitForFinished(5000));
  QTRY_VERIFY_WITH_TIMEOUT(child<QLabel>(w, "linkStateLabel")->text().contains("LOST"), 3000);
}

QTEST_MAIN(GuiTest)
#include "test_gui.moc"

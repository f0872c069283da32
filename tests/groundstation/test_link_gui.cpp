// The window against a small real agent link on loopback (test_agent.hpp; QtTest, offscreen):
// why the link does not come up, shown persistently (a closed port, another key); the agent's
// drop counters; the latched states and Reset; two windows on one agent keeping their gains
// in sync without losing unapplied edits; the visible region and the target warning. Waits
// are QTRY_* on conditions, never fixed sleeps.
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include <QDoubleSpinBox>
#include <QLabel>
#include <QPushButton>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTimer>
#include <QtTest>
#include <cmath>
#include <memory>

#include "commands_panel.hpp"
#include "gains_panel.hpp"
#include "gui_support.hpp"
#include "main_window.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/protocol/auth.hpp"
#include "test_agent.hpp"
#include "trajectory_view.hpp"

using namespace pingpose;
using namespace pingpose::gs;
using namespace pingpose::gs::ui;

namespace {

std::uint16_t closedPort() {
  boost::asio::io_context io;
  boost::asio::ip::udp::socket s(
      io, boost::asio::ip::udp::endpoint(boost::asio::ip::make_address("127.0.0.1"), 0));
  return s.local_endpoint().port();
}

// The resolved: section of the default rig, as dumpAgentConfig writes it.
std::string defaultResolvedYaml() {
  const CameraModel m = CameraModel::defaultVga();
  auto p = loadPatternFile(defaultPatternPath());
  const Pattern pattern = p ? p.value() : Pattern{};
  QString y = QString(
                  "resolved:\n  camera: {width_px: %1, height_px: %2, fx_px: %3, fy_px: %4, "
                  "cx_px: %5, cy_px: %6, distortion: []}\n  pattern:\n    ball_diameter_m: %7\n"
                  "    markers:\n")
                  .arg(m.width_px)
                  .arg(m.height_px)
                  .arg(m.fx_px, 0, 'g', 17)
                  .arg(m.fy_px, 0, 'g', 17)
                  .arg(m.cx_px, 0, 'g', 17)
                  .arg(m.cy_px, 0, 'g', 17)
                  .arg(pattern.ball_diameter_m, 0, 'g', 17);
  for (std::size_t i = 0; i < 4; ++i)
    y += QString("      %1: [%2, %3, %4]\n")
             .arg(kMarkerNames[i])
             .arg(pattern.markers_m[i].x(), 0, 'g', 17)
             .arg(pattern.markers_m[i].y(), 0, 'g', 17)
             .arg(pattern.markers_m[i].z(), 0, 'g', 17);
  return y.toStdString();
}

}  // namespace

class LinkGuiTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void init();
  void cleanup();
  void diagnosisShowsUntilConnected();
  void latchedStatesAndReset();
  void twoWindowsKeepTheirGainsInSync();
  void visibleRegionAndTargetWarning();

 private:
  template <class T>
  static T* child(QObject& w, const char* name) {
    return test::child<T>(w, name);
  }
  static QString flightState(MainWindow& w) { return child<QLabel>(w, "flightStateLabel")->text(); }
  std::unique_ptr<MainWindow> window(const QString& key_path, std::uint16_t port) {
    MainWindowOptions o;
    o.address = QString("127.0.0.1:%1").arg(port);
    o.key_path = key_path;
    o.connect = true;
    auto w = std::make_unique<MainWindow>(o);
    w->setConfirmFunction([](const QString&, const QString&) { return true; });
    w->resize(1280, 720);
    w->show();
    return w;
  }
  // The agent's telemetry while a test runs: a state every 20 ms in the handler's flight
  // state, hovering at (1.6, 0, 0.8) facing the pattern.
  void sendState() {
    protocol::StateMessage s;
    s.time_us = ++tick_ * 20000;
    s.flight_state = agent_->handler().state();
    s.pose_valid = true;
    s.position_m = {1.6, 0.0, 0.8};
    s.rpy_rad = {0, 0, kPi};
    s.setpoint_position_m = {1.6, 0.0, 0.8};
    s.setpoint_yaw_rad = kPi;
    agent_->link().sendState(s);
  }

  QTemporaryDir dir_;
  QString key_path_, other_key_path_;
  std::unique_ptr<test::TestAgent> agent_;
  QTimer telemetry_;
  std::uint64_t tick_ = 0;
};

void LinkGuiTest::initTestCase() {
  QStandardPaths::setTestModeEnabled(true);  // QSettings away from the user's
  QVERIFY(dir_.isValid());
  key_path_ = dir_.filePath("agent.key");
  other_key_path_ = dir_.filePath("other.key");
  QVERIFY(protocol::loadOrCreateKeyFile(key_path_.toStdString()).ok());
  QVERIFY(protocol::loadOrCreateKeyFile(other_key_path_.toStdString()).ok());
  connect(&telemetry_, &QTimer::timeout, this, [this] {
    if (agent_) sendState();
  });
}

void LinkGuiTest::init() {
  auto key = protocol::loadOrCreateKeyFile(key_path_.toStdString());
  QVERIFY(key.ok());
  agent_ = std::make_unique<test::TestAgent>(key.value());
  agent_->handler().setExtraYaml(defaultResolvedYaml());
  telemetry_.start(20);
}

void LinkGuiTest::cleanup() {
  telemetry_.stop();
  agent_.reset();
}

void LinkGuiTest::diagnosisShowsUntilConnected() {
  // Nothing listens: "no agent at", above the views, not a passing status-bar message.
  const std::uint16_t port = closedPort();
  auto w = window(key_path_, port);
  QLabel* diagnosis = child<QLabel>(*w, "linkDiagnosisLabel");
  QTRY_VERIFY_WITH_TIMEOUT(
      diagnosis->isVisible() &&
          diagnosis->text().contains(QString("no agent at 127.0.0.1:%1").arg(port)),
      5000);
  QVERIFY(child<QLabel>(*w, "linkStateLabel")->text().contains("NO AGENT"));
  // It stays while nothing changes (the status bar's messages time out, this does not).
  const qint64 until = QDateTime::currentMSecsSinceEpoch() + 1500;
  while (QDateTime::currentMSecsSinceEpoch() < until) {
    QTest::qWait(50);
    QVERIFY(diagnosis->isVisible());
  }

  // The agent answers, but signs with another key.
  QVERIFY(w->connectToAgent(QString("127.0.0.1:%1").arg(agent_->port()), other_key_path_));
  QTRY_VERIFY_WITH_TIMEOUT(diagnosis->isVisible() &&
                               diagnosis->text().contains("does not accept this key") &&
                               diagnosis->text().contains(QString("%1").arg(agent_->port())),
                           5000);
  QVERIFY(child<QLabel>(*w, "linkStateLabel")->text().contains("KEY"));

  // The right key: the banner goes, and the agent's counters show what it dropped from the
  // wrong-key attempt, by reason.
  QVERIFY(w->connectToAgent(QString("127.0.0.1:%1").arg(agent_->port()), key_path_));
  QTRY_VERIFY_WITH_TIMEOUT(!diagnosis->isVisible(), 5000);
  QTRY_VERIFY_WITH_TIMEOUT(w->session().link().state == LinkStatus::State::kConnected &&
                               child<QLabel>(*w, "linkStateLabel")->text().startsWith("connected"),
                           5000);
  agent_->link().sendLinkStats(tick_ * 20000);
  QLabel* drops = child<QLabel>(*w, "agentDropsLabel");
  QTRY_VERIFY_WITH_TIMEOUT(drops->isVisible() && drops->text().contains("bad_tag "), 5000);
  QVERIFY2(drops->text().startsWith("dropped: "), qPrintable(drops->text()));
  QVERIFY2(!drops->text().contains(" 0"), qPrintable(drops->text()));  // non-zero reasons only
  QVERIFY(drops->toolTip().contains("agent link: received"));
}

void LinkGuiTest::latchedStatesAndReset() {
  auto w = window(key_path_, agent_->port());
  QTRY_VERIFY_WITH_TIMEOUT(w->session().link().state == LinkStatus::State::kConnected, 5000);
  QTRY_COMPARE_WITH_TIMEOUT(flightState(*w), QString("IDLE"), 5000);
  QPushButton* reset = child<QPushButton>(*w, "resetButton");
  QVERIFY(reset->isEnabled());  // idle: allowed, a no-op for the agent

  agent_->handler().setState(protocol::FlightState::kHovering);
  QTRY_COMPARE_WITH_TIMEOUT(flightState(*w), QString("HOVERING"), 5000);
  QVERIFY(!reset->isEnabled());

  // F12: the emergency stop latches; the label says so and how to leave it.
  QTest::keyClick(w.get(), Qt::Key_F12);
  QTRY_VERIFY_WITH_TIMEOUT(flightState(*w).contains("EMERGENCY STOPPED"), 5000);
  QVERIFY2(flightState(*w).contains("latched: send Reset"), qPrintable(flightState(*w)));
  QTRY_VERIFY_WITH_TIMEOUT(reset->isEnabled(), 2000);
  if (const char* shot = std::getenv("PINGPOSE_GS_LATCHED_SCREENSHOT"))
    QVERIFY(w->grab().save(shot));
  QTest::mouseClick(reset, Qt::LeftButton);
  QLabel* status = child<QLabel>(*w, "status_reset");
  QTRY_VERIFY_WITH_TIMEOUT(status->text().startsWith("accepted"), 5000);
  QCOMPARE(agent_->handler().state(), protocol::FlightState::kIdle);
  QTRY_COMPARE_WITH_TIMEOUT(flightState(*w), QString("IDLE"), 5000);

  agent_->handler().setState(protocol::FlightState::kCrashed);
  QTRY_VERIFY_WITH_TIMEOUT(flightState(*w).contains("CRASHED"), 5000);
  QVERIFY(flightState(*w).contains("send Reset"));
  QVERIFY(reset->isEnabled());
  agent_->handler().setState(protocol::FlightState::kArmed);
  QTRY_VERIFY_WITH_TIMEOUT(!reset->isEnabled(), 5000);
  QTest::mouseClick(reset, Qt::LeftButton);  // disabled: nothing sent
  QVERIFY(w->session().commands().latest(protocol::CommandKind::kReset)->phase ==
          CommandPhase::kAccepted);
}

void LinkGuiTest::twoWindowsKeepTheirGainsInSync() {
  auto a = window(key_path_, agent_->port());
  auto b = window(key_path_, agent_->port());
  QTRY_VERIFY_WITH_TIMEOUT(a->gains()->hasAgentGains() && b->gains()->hasAgentGains(), 5000);
  QCOMPARE(b->gains()->appliedGains()[protocol::Axis::kThrust].kp, 6.0);

  // b's operator edits roll kp and does not apply it: marked, and kept below.
  auto* b_roll_kp = child<QDoubleSpinBox>(*b, "gain_roll_0");
  b_roll_kp->setValue(0.9);
  QVERIFY(b->gains()->isMarked(protocol::Axis::kRoll, 0));
  QCOMPARE(b->gains()->markedCount(), 1);

  // a applies a thrust kp change; the agent takes it (configuration version 1).
  child<QDoubleSpinBox>(*a, "gain_thrust_0")->setValue(6.5);
  QTest::mouseClick(child<QPushButton>(*a, "applyGains_thrust"), Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(child<QLabel>(*a, "gainStatus_thrust")->text().startsWith("accepted"),
                           5000);
  QCOMPARE(agent_->handler().configVersion(), 1u);
  auto* b_thrust_kp = child<QDoubleSpinBox>(*b, "gain_thrust_0");
  QCOMPARE(b_thrust_kp->value(), 6.0);

  // The agent's next heartbeat carries the new version: b fetches and shows the new value.
  agent_->heartbeat();
  QTRY_COMPARE_WITH_TIMEOUT(b_thrust_kp->value(), 6.5, 5000);
  QCOMPARE(b->gains()->appliedGains()[protocol::Axis::kThrust].kp, 6.5);
  QVERIFY(!b->gains()->isMarked(protocol::Axis::kThrust, 0));
  // The unapplied edit is still there, still marked, and said so.
  QCOMPARE(b_roll_kp->value(), 0.9);
  QVERIFY(b->gains()->isMarked(protocol::Axis::kRoll, 0));
  QCOMPARE(b->gains()->markedCount(), 1);
  const QString message = child<QLabel>(*b, "gainsMessage")->text();
  QVERIFY2(message.contains("configuration version 0 -> 1") && message.contains("marked"),
           qPrintable(message));
  // Revert drops the edit: nothing marked.
  b->gains()->revert();
  QCOMPARE(b->gains()->markedCount(), 0);
  QCOMPARE(b_roll_kp->value(), 0.75);
}

void LinkGuiTest::visibleRegionAndTargetWarning() {
  auto w = window(key_path_, agent_->port());
  agent_->handler().setState(protocol::FlightState::kHovering);
  QTRY_VERIFY_WITH_TIMEOUT(w->envelope().has_value(), 5000);
  TrajectoryView* t = w->trajectory();
  QTRY_VERIFY_WITH_TIMEOUT(t->topGrid() && t->sideGrid(), 5000);
  // Shaded at the set-point's height and yaw: the hover is in view, far off to the side not.
  QCOMPARE(t->topGrid()->fixed, 0.8);
  QVERIFY(t->topGrid()->marginAt(1.6, 0.0) >= w->envelope()->config.margin_px);
  QVERIFY(t->topGrid()->marginAt(0.6, 2.5) < 0);
  QVERIFY2(t->title(true).contains("z 0.80 m, yaw 180"), qPrintable(t->title(true)));
  QVERIFY2(t->title(false).contains("y 0.00 m, yaw 180"), qPrintable(t->title(false)));

  // A target the agent would refuse: drawn, and the reason in the commands panel.
  QLabel* warning = child<QLabel>(*w, "setpointEnvelopeWarning");
  QVERIFY(!t->targetShown());
  child<QDoubleSpinBox>(*w, "setpointY")->setValue(1.5);
  child<QDoubleSpinBox>(*w, "setpointZ")->setValue(1.0);
  child<QDoubleSpinBox>(*w, "setpointX")->setValue(1.4);
  QTRY_VERIFY_WITH_TIMEOUT(t->targetShown() && t->targetRefused(), 3000);
  QVERIFY(warning->isVisible());
  QVERIFY2(warning->text().startsWith("The agent would refuse this target: the pattern"),
           qPrintable(warning->text()));
  if (const char* shot = std::getenv("PINGPOSE_GS_TARGET_SCREENSHOT"))
    QVERIFY(w->grab().save(shot));
  // One it would accept.
  child<QDoubleSpinBox>(*w, "setpointY")->setValue(0.1);
  child<QDoubleSpinBox>(*w, "setpointX")->setValue(1.8);
  QTRY_VERIFY_WITH_TIMEOUT(t->targetShown() && !t->targetRefused(), 3000);
  QVERIFY2(warning->text().contains("stays in view"), qPrintable(warning->text()));
  // "From current": nothing typed, nothing drawn.
  QTest::mouseClick(child<QPushButton>(*w, "setpointFromCurrentButton"), Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(!t->targetShown() && !warning->isVisible(), 3000);
}

QTEST_MAIN(LinkGuiTest)
#include "test_link_gui.moc"

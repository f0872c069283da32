// The GUI's widgets without an agent (offscreen): plot windows and pause, gain editing and
// presets, confirmations before commands, the autopilot panel.
#include <QDoubleSpinBox>
#include <QLabel>
#include <QPushButton>
#include <QTemporaryDir>
#include <QtTest>

#include "autopilot_view.hpp"
#include "commands_panel.hpp"
#include "gains_panel.hpp"
#include "pingpose/gs/link_health.hpp"
#include "plots_view.hpp"
#include "trajectory_view.hpp"

using namespace pingpose;
using namespace pingpose::gs;

namespace {
protocol::StateMessage sample(std::uint64_t i) {
  protocol::StateMessage s;
  s.time_us = i * 16667;
  s.pose_valid = true;
  s.position_m = {1.6 + 0.01 * std::sin(i * 0.01), 0, 0.8};
  s.setpoint_position_m = {1.6, 0, 0.8};
  return s;
}
}  // namespace

class WidgetsTest : public QObject {
  Q_OBJECT
 private slots:
  void plotsFollowTheWindowAndPause();
  void gainsStepRevertAndPresets();
  void commandsAskBeforeArmingAndTakeOff();
  void gainsKeepUnappliedEditsWhenTheAgentChanges();
  void resetFollowsTheFlightState();
  void trajectoryShadesTheVisibleRegion();
  void autopilotPanelShowsTheStatusAndItsLevels();
};

void WidgetsTest::plotsFollowTheWindowAndPause() {
  TelemetryStore store;
  std::uint64_t i = 0;
  for (; i < 120 * 60; ++i) store.add(sample(i));
  ui::PlotsView view;
  view.resize(900, 700);
  view.show();
  view.showTab(0);
  view.setWindowSeconds(10);
  QVERIFY(view.refresh(store));
  // 10 s of 60 Hz: every sample is drawn (no decimation needed).
  QVERIFY(std::abs(view.pointCount(0, 0) - 601) <= 1);
  // The whole session is decimated to at most two points per bucket.
  view.setWindowSeconds(0);
  QVERIFY(view.refresh(store));
  QVERIFY(view.pointCount(0, 0) < 120 * 60);
  QVERIFY(view.pointCount(0, 0) > 400);
  // Nothing changed: no redraw.
  QVERIFY(!view.refresh(store));
  // Paused: new data does not move the view.
  view.setWindowSeconds(10);
  view.setPaused(true);
  QVERIFY(view.refresh(store));
  const int before = view.pointCount(0, 0);
  for (int k = 0; k < 600; ++k) store.add(sample(i++));
  QVERIFY(!view.refresh(store));
  QCOMPARE(view.pointCount(0, 0), before);
  view.setPaused(false);
  QVERIFY(view.refresh(store));
  // No truth in the store: the truth traces are empty and hidden.
  QCOMPARE(view.pointCount(0, 2), 0);
}

void WidgetsTest::gainsStepRevertAndPresets() {
  std::vector<protocol::CommandBody> sent;
  std::uint64_t next = 0;  // 0: "not connected" for the first apply
  ui::GainsPanel panel([&](const protocol::CommandBody& b) {
    sent.push_back(b);
    return next;
  });
  GainSet g;
  for (int a = 0; a < protocol::kAxisCount; ++a)
    g.axes[static_cast<std::size_t>(a)] = {1.0 + a, 0.5, 0.25, -1, 1, 0.1};
  panel.setAgentGains(g);
  QCOMPARE(panel.editorGains(), g);
  panel.step(10);
  QCOMPARE(panel.editorGains()[protocol::Axis::kYaw].kp, 3.0 * 1.1);
  QCOMPARE(panel.editorGains()[protocol::Axis::kYaw].output_max, 1.0);
  panel.revert();
  QCOMPARE(panel.editorGains(), g);

  QVERIFY(!panel.applyAxis(protocol::Axis::kRoll));
  QCOMPARE(panel.findChild<QLabel*>("gainStatus_roll")->text(), QString("not connected"));
  next = 7;
  QVERIFY(panel.applyAxis(protocol::Axis::kPitch));
  const auto& cmd = std::get<protocol::SetGainsCmd>(sent.back());
  QCOMPARE(cmd.axis, protocol::Axis::kPitch);
  QCOMPARE(cmd.kp, 2.0);
  QVERIFY(cmd.limits_given);
  // An invalid editor value is not sent.
  panel.findChild<QDoubleSpinBox*>("gain_thrust_3")->setValue(5);  // out min above out max
  const std::size_t count = sent.size();
  QVERIFY(!panel.applyAxis(protocol::Axis::kThrust));
  QCOMPARE(sent.size(), count);
  QVERIFY(panel.findChild<QLabel*>("gainStatus_thrust")->text().contains("output_min"));

  QTemporaryDir dir;
  panel.revert();
  panel.step(-20);
  const GainSet stepped = panel.editorGains();
  QVERIFY(!panel.savePreset(dir.filePath("p.yaml")));
  panel.revert();
  QVERIFY(!panel.loadPreset(dir.filePath("p.yaml")));
  QCOMPARE(panel.editorGains(), stepped);
  const auto err = panel.loadPreset(dir.filePath("missing.yaml"));
  QVERIFY(err.has_value());
  QVERIFY(panel.findChild<QLabel*>("gainsMessage")->text().contains("missing.yaml"));
}

void WidgetsTest::commandsAskBeforeArmingAndTakeOff() {
  std::vector<protocol::CommandBody> sent;
  QStringList asked;
  bool answer = false;
  ui::ConfirmFn confirm = [&](const QString& title, const QString&) {
    asked << title;
    return answer;
  };
  ui::CommandsPanel panel(
      [&](const protocol::CommandBody& b) {
        sent.push_back(b);
        return std::uint64_t{1};
      },
      &confirm);
  QTest::mouseClick(panel.findChild<QPushButton*>("armButton"), Qt::LeftButton);
  QTest::mouseClick(panel.findChild<QPushButton*>("takeOffButton"), Qt::LeftButton);
  QCOMPARE(asked, (QStringList{"Arm", "Take-off"}));
  QVERIFY(sent.empty());
  answer = true;
  panel.findChild<QDoubleSpinBox*>("takeOffHeight")->setValue(1.1);
  QTest::mouseClick(panel.findChild<QPushButton*>("takeOffButton"), Qt::LeftButton);
  QCOMPARE(sent.size(), std::size_t{1});
  QCOMPARE(std::get<protocol::TakeOffCmd>(sent[0]).height_m, 1.1);
  // Landing and hold need no confirmation.
  QTest::mouseClick(panel.findChild<QPushButton*>("landButton"), Qt::LeftButton);
  QCOMPARE(asked.size(), 3);
  QCOMPARE(sent.size(), std::size_t{2});
  QVERIFY(std::holds_alternative<protocol::LandCmd>(sent[1]));
}

void WidgetsTest::gainsKeepUnappliedEditsWhenTheAgentChanges() {
  ui::GainsPanel panel([](const protocol::CommandBody&) { return std::uint64_t{1}; });
  GainSet g;
  for (int a = 0; a < protocol::kAxisCount; ++a)
    g.axes[static_cast<std::size_t>(a)] = {1.0 + a, 0.5, 0.25, -1, 1, 0.1};
  panel.setAgentGains(g);
  QCOMPARE(panel.markedCount(), 0);
  panel.findChild<QDoubleSpinBox*>("gain_yaw_1")->setValue(0.7);  // yaw ki, not applied
  QVERIFY(panel.isMarked(protocol::Axis::kYaw, 1));
  QVERIFY(panel.findChild<QDoubleSpinBox*>("gain_yaw_1")->toolTip().contains("not applied"));
  // The agent changed roll kp and yaw ki meanwhile (another ground station).
  GainSet agent = g;
  agent[protocol::Axis::kRoll].kp = 1.25;
  agent[protocol::Axis::kYaw].ki = 0.6;
  panel.setAgentGains(agent, "configuration version 1 -> 2");
  QCOMPARE(panel.editorGains()[protocol::Axis::kRoll].kp, 1.25);
  QCOMPARE(panel.editorGains()[protocol::Axis::kYaw].ki, 0.7);  // the edit stays
  QVERIFY(panel.isMarked(protocol::Axis::kYaw, 1));
  QCOMPARE(panel.markedCount(), 1);
  QCOMPARE(panel.appliedGains(), agent);
  QVERIFY(panel.findChild<QLabel*>("gainsMessage")->text().contains("1 edit"));
  // Editing back to the agent's value clears the mark.
  panel.findChild<QDoubleSpinBox*>("gain_yaw_1")->setValue(0.6);
  QCOMPARE(panel.markedCount(), 0);

  // Presets carry no output limits: loading keeps the editor's.
  QTemporaryDir dir;
  GainSet other = agent;
  other[protocol::Axis::kThrust].kp = 7;
  other[protocol::Axis::kThrust].output_max = 9;
  QVERIFY(!saveGainPreset(dir.filePath("p.yaml").toStdString(), other));
  QVERIFY(!panel.loadPreset(dir.filePath("p.yaml")));
  QCOMPARE(panel.editorGains()[protocol::Axis::kThrust].kp, 7.0);
  QCOMPARE(panel.editorGains()[protocol::Axis::kThrust].output_max, 1.0);
  QVERIFY(panel.isMarked(protocol::Axis::kThrust, 0));
}

void WidgetsTest::resetFollowsTheFlightState() {
  std::vector<protocol::CommandBody> sent;
  ui::ConfirmFn confirm = [](const QString&, const QString&) { return true; };
  ui::CommandsPanel panel(
      [&](const protocol::CommandBody& b) {
        sent.push_back(b);
        return std::uint64_t{1};
      },
      &confirm);
  auto* reset = panel.findChild<QPushButton*>("resetButton");
  QVERIFY(reset);
  GroundSession session;
  panel.refresh(session);
  QVERIFY(!reset->isEnabled());  // no state yet
  using FS = protocol::FlightState;
  for (FS fs : {FS::kEmergencyStopped, FS::kCrashed, FS::kIdle, FS::kLanded, FS::kArmed,
                FS::kHovering, FS::kFailsafe}) {
    protocol::StateMessage s = sample(static_cast<std::uint64_t>(fs) + 1);
    s.flight_state = fs;
    session.ingest(s);
    panel.refresh(session);
    QCOMPARE(reset->isEnabled(), resetAllowed(fs));
  }
  session.ingest([] {
    protocol::StateMessage s = sample(20);
    s.flight_state = FS::kCrashed;
    return s;
  }());
  panel.refresh(session);
  QTest::mouseClick(reset, Qt::LeftButton);
  QCOMPARE(sent.size(), std::size_t{1});
  QVERIFY(std::holds_alternative<protocol::ResetCmd>(sent[0]));
}

void WidgetsTest::trajectoryShadesTheVisibleRegion() {
  ui::TrajectoryView view;
  view.resize(640, 300);
  view.show();
  TelemetryStore store;
  protocol::StateMessage s = sample(1);
  s.setpoint_yaw_rad = 3.14159265358979323846;
  store.add(s);
  QVERIFY(view.refresh(store));
  QVERIFY(view.topGrid() == nullptr);  // no envelope yet: nothing shaded
  view.setEnvelope(EnvelopeModel{});
  QVERIFY(view.refresh(store));
  QVERIFY(view.topGrid() && view.sideGrid());
  QCOMPARE(view.topGrid()->fixed, 0.8);
  QCOMPARE(view.sideGrid()->fixed, 0.0);
  QVERIFY(view.topGrid()->marginAt(1.6, 0.0) >= EnvelopeConfig{}.margin_px);
  QVERIFY(view.topGrid()->marginAt(0.6, 2.5) < 0);
  QVERIFY(view.title(true).contains("z 0.80 m, yaw 180"));
  // The set-point climbs: the top view follows its height.
  s = sample(2);
  s.setpoint_position_m = {1.6, 0.2, 1.3};
  s.setpoint_yaw_rad = 3.14159265358979323846;
  store.add(s);
  QVERIFY(view.refresh(store, true));
  QCOMPARE(view.topGrid()->fixed, 1.3);
  QCOMPARE(view.sideGrid()->fixed, 0.2);
  QVERIFY(!view.targetShown());
  view.setTarget(SetpointPose{Eigen::Vector3d(1.4, 1.5, 1.0), 3.1}, true);
  QVERIFY(view.refresh(store));
  QVERIFY(view.targetShown() && view.targetRefused());
  view.setTarget(std::nullopt, false);
  QVERIFY(view.refresh(store));
  QVERIFY(!view.targetShown());
  if (const char* shot = std::getenv("PINGPOSE_GS_TRAJECTORY_SCREENSHOT")) {
    view.setTarget(SetpointPose{Eigen::Vector3d(1.4, 1.5, 1.0), 3.1}, true);
    view.refresh(store, true);
    QVERIFY(view.grab().save(shot));
  }
}

void WidgetsTest::autopilotPanelShowsTheStatusAndItsLevels() {
  GroundSession session;
  ui::AutopilotView view;
  view.resize(330, 260);
  view.show();
  view.refresh(session);
  QVERIFY(!view.panel().present);
  QVERIFY(view.findChild<QLabel*>("autopilotEmpty")->isVisible());
  QVERIFY(!view.findChild<QLabel*>("autopilotHeadline")->isVisible());

  protocol::AutopilotStatus a;
  a.time_us = 1'000'000;
  a.connected = true;
  a.armed = true;
  a.system_status = protocol::AutopilotSystemStatus::kActive;
  a.landed_state = protocol::LandedState::kInAir;
  a.custom_mode = 393216;
  a.battery_voltage_v = 16.2;
  a.battery_remaining_pct = 87;
  a.autopilot = "PX4";
  a.mode = "OFFBOARD";
  a.phase = "engaged";
  a.link = "udp-listen:0.0.0.0:14540";
  session.ingest(sample(60));  // agent time 1.0 s
  session.ingest(a);
  view.refresh(session);
  QVERIFY(view.panel().present);
  QVERIFY(!view.findChild<QLabel*>("autopilotEmpty")->isVisible());
  auto* headline = view.findChild<QLabel*>("autopilotHeadline");
  QCOMPARE(headline->text(), QString("PX4 OFFBOARD ARMED 87 %"));
  QVERIFY(headline->styleSheet().contains(ui::panelLevelBackground(PanelLevel::kGood)));
  QCOMPARE(view.valueLabel("link")->text(), QString("up"));
  QCOMPARE(view.valueLabel("mode")->text(), QString("OFFBOARD (custom_mode 393216)"));
  QCOMPARE(view.valueLabel("armed")->text(), QString("ARMED"));
  QCOMPARE(view.valueLabel("battery")->text(), QString("16.20 V, 87 %"));
  QCOMPARE(view.valueLabel("landed")->text(), QString("in the air"));
  QCOMPARE(view.valueLabel("phase")->text(), QString("engaged"));
  QCOMPARE(view.valueLabel("transport")->text(), QString("udp-listen:0.0.0.0:14540"));
  QVERIFY(view.valueLabel("link")->styleSheet().contains(ui::panelLevelColour(PanelLevel::kGood)));

  // The autopilot's heartbeat stops: the link row and the headline say so, in red.
  a.time_us = 1'500'000;
  a.connected = false;
  session.ingest(a);
  view.refresh(session);
  QCOMPARE(headline->text(), QString("AUTOPILOT LOST"));
  QVERIFY(headline->styleSheet().contains(ui::panelLevelBackground(PanelLevel::kBad)));
  QVERIFY(view.valueLabel("link")->text().startsWith("LOST"));
  QVERIFY(view.valueLabel("link")->styleSheet().contains(ui::panelLevelColour(PanelLevel::kBad)));
  // PINGPOSE_GS_AUTOPILOT_LOST_SCREENSHOT=FILE: the panel of a lost autopilot, to look at.
  if (const QByteArray shot = qgetenv("PINGPOSE_GS_AUTOPILOT_LOST_SCREENSHOT"); !shot.isEmpty())
    QVERIFY(view.grab().save(QString::fromUtf8(shot), "PNG"));

  // No status for longer than kAutopilotStaleS while states keep coming: stale, and its age
  // keeps counting.
  session.ingest(sample(300));  // 5.0 s
  view.refresh(session);
  QCOMPARE(headline->text(), QString("AUTOPILOT STALE"));
  QCOMPARE(view.valueLabel("link")->text(), QString("no status from the agent for 3.5 s"));
  session.ingest(sample(360));  // 6.0 s
  view.refresh(session);
  QCOMPARE(view.valueLabel("link")->text(), QString("no status from the agent for 4.5 s"));
}

QTEST_MAIN(WidgetsTest)
#include "test_widgets.moc"

// The parameter manager and the gain editor's checks, offscreen, without an agent: range
// errors that show instead of being ignored, a question before a large gain step, the units
// and axes of each loop, the parameter table (difference from defaults, pending edits, live
// or after restart, files), and Statistics beside Gains in the window.
#include <QCheckBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QtTest>
#include <fstream>
#include <sstream>

#include "gains_panel.hpp"
#include "main_window.hpp"
#include "params_panel.hpp"
#include "trajectory_view.hpp"

using namespace pingpose;
using namespace pingpose::gs;

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// A small schema in get_schema's layout (PROTOCOL.md 4.2).
const char* kSchema = R"(schema_version: 1
keys:
  - {key: camera.rate_hz, type: number, unit: Hz, min: 0, max: 1000, min_open: true, range: "must be in (0, 1000]", default: 60, description: camera frame rate = control rate}
  - {key: control.roll.kp, type: number, unit: rad/m, min: 0, range: "must be >= 0", default: 1, live: set_gains, description: proportional gain}
  - {key: control.roll.ki, type: number, unit: rad/(m s), min: 0, range: "must be >= 0", default: 0.4, live: set_gains, description: integral gain}
  - {key: control.roll.kd, type: number, unit: rad s/m, min: 0, range: "must be >= 0", default: 0.6, live: set_gains, description: derivative gain (on the measurement)}
  - {key: agent.clock, type: enum, choices: [lockstep, realtime], default: lockstep, description: lockstep | realtime}
)";
const char* kConfig =
    "camera: {rate_hz: 60}\ncontrol: {roll: {kp: 2, ki: 0.4, kd: 0.6}}\nagent: {clock: lockstep}\n"
    "resolved: {camera: {width_px: 640}}\n";

GainSet someGains() {
  GainSet g;
  for (int a = 0; a < protocol::kAxisCount; ++a)
    g.axes[static_cast<std::size_t>(a)] = {1.0 + a, 0.5, 0.25, -1, 1, 0.1};
  g[protocol::Axis::kThrust].kp = 6;
  return g;
}

// Types text into a spin box as an operator does (select all, type, Enter).
void typeInto(QDoubleSpinBox* box, const QString& text) {
  box->setFocus();
  box->selectAll();
  QTest::keyClicks(box, text);
  QTest::keyClick(box, Qt::Key_Return);
}

}  // namespace

class ParamsGuiTest : public QObject {
  Q_OBJECT
 private slots:
  void gainsShowATypedNegativeAsAnError();
  void gainsAskBeforeALargeStep();
  void gainsNameTheUnitAndAxisOfEachLoop();
  void paramsShowDefaultsEditsAndWhereTheyApply();
  void paramsSaveAndLoadFiles();
  void statisticsAndGainsAreVisibleTogether();
  void sceneShowsTheFieldOfViewAttitudeAndFrames();
};

void ParamsGuiTest::gainsShowATypedNegativeAsAnError() {
  std::vector<protocol::CommandBody> sent;
  ui::GainsPanel panel([&](const protocol::CommandBody& b) {
    sent.push_back(b);
    return std::uint64_t{1};
  });
  panel.show();
  panel.setAgentGains(someGains());
  auto* kp = panel.findChild<QDoubleSpinBox*>("gain_roll_0");
  typeInto(kp, "-5");
  // Before: the field's range started at 0 and "-5" was silently dropped.
  QCOMPARE(kp->value(), -5.0);
  QCOMPARE(panel.fieldError(protocol::Axis::kRoll, 0), QString("roll.kp: must be >= 0, not -5"));
  QVERIFY(kp->styleSheet().contains("#ff9c9c"));
  QCOMPARE(panel.findChild<QLabel*>("gainStatus_roll")->text(),
           QString("roll.kp: must be >= 0, not -5"));
  QVERIFY(!panel.applyAxis(protocol::Axis::kRoll));
  QVERIFY(sent.empty());
  QVERIFY(panel.findChild<QLabel*>("gainStatus_roll")->text().startsWith("not sent: roll.kp"));
  // Above the agent's link.gain_max: an error too.
  panel.setGainMax(100);
  typeInto(kp, "150");
  QCOMPARE(panel.fieldError(protocol::Axis::kRoll, 0),
           QString("roll.kp: must be <= 100 (link.gain_max), not 150"));
  typeInto(kp, "1.5");
  QVERIFY(panel.fieldError(protocol::Axis::kRoll, 0).isEmpty());
  QVERIFY(kp->styleSheet().contains("#ffe08a"));  // edited, not applied
  QVERIFY(panel.findChild<QLabel*>("gainStatus_roll")->text().isEmpty());
  QVERIFY(panel.applyAxis(protocol::Axis::kRoll));
  QCOMPARE(std::get<protocol::SetGainsCmd>(sent.back()).kp, 1.5);
}

void ParamsGuiTest::gainsAskBeforeALargeStep() {
  std::vector<protocol::CommandBody> sent;
  QStringList asked;
  bool answer = false;
  ui::ConfirmFn confirm = [&](const QString&, const QString& text) {
    asked << text;
    return answer;
  };
  ui::GainsPanel panel(
      [&](const protocol::CommandBody& b) {
        sent.push_back(b);
        return std::uint64_t{1};
      },
      &confirm);
  panel.setAgentGains(someGains());
  panel.findChild<QDoubleSpinBox*>("gain_thrust_0")->setValue(500);
  // Before: kp 6 -> 500 was sent at once.
  QVERIFY(!panel.applyAxis(protocol::Axis::kThrust));
  QVERIFY(sent.empty());
  QCOMPARE(asked.size(), 1);
  QVERIFY(asked[0].contains("thrust.kp 6 -> 500"));
  QVERIFY(panel.findChild<QLabel*>("gainStatus_thrust")->text().contains("not confirmed"));
  answer = true;
  QVERIFY(panel.applyAxis(protocol::Axis::kThrust));
  QCOMPARE(std::get<protocol::SetGainsCmd>(sent.back()).kp, 500.0);
  // A 10 % step is not asked about.
  panel.findChild<QDoubleSpinBox*>("gain_roll_0")->setValue(1.1);
  QVERIFY(panel.applyAxis(protocol::Axis::kRoll));
  QCOMPARE(asked.size(), 2);
}

void ParamsGuiTest::gainsNameTheUnitAndAxisOfEachLoop() {
  ui::GainsPanel panel([](const protocol::CommandBody&) { return std::uint64_t{0}; });
  auto text = [&](const char* loop) {
    return panel.findChild<QLabel*>(QString("gainLoop_%1").arg(loop))->text();
  };
  QVERIFY(text("roll").contains("lateral y -&gt; roll angle") ||
          text("roll").contains("lateral y -> roll angle"));
  QVERIFY(text("roll").contains("kp rad/m"));
  QVERIFY(text("pitch").contains("forward x"));
  QVERIFY(text("yaw").contains("kp 1/s"));
  QVERIFY(text("thrust").contains("height z"));
  QVERIFY(text("thrust").contains("kp N/m"));
  QVERIFY(text("thrust").contains("out N"));
}

void ParamsGuiTest::paramsShowDefaultsEditsAndWhereTheyApply() {
  std::vector<protocol::CommandBody> sent;
  ui::ConfirmFn confirm = [](const QString&, const QString&) { return true; };
  ui::ParamsPanel panel(
      [&](const protocol::CommandBody& b) {
        sent.push_back(b);
        return std::uint64_t{1};
      },
      &confirm);
  panel.resize(1200, 400);
  panel.show();
  QVERIFY(!panel.setSchema(kSchema));
  panel.setAgentConfig(kConfig);
  QTableWidget* t = panel.table();
  QCOMPARE(t->rowCount(), 5);
  const int kp = panel.rowOf("control.roll.kp");
  const int rate = panel.rowOf("camera.rate_hz");
  QCOMPARE(t->item(kp, ui::ParamsPanel::kValue)->text(), QString("2"));
  QCOMPARE(t->item(kp, ui::ParamsPanel::kUnit)->text(), QString("rad/m"));
  QCOMPARE(t->item(kp, ui::ParamsPanel::kRange)->text(), QString(">= 0"));
  QCOMPARE(t->item(kp, ui::ParamsPanel::kApplies)->text(), QString("live (set_gains)"));
  QCOMPARE(t->item(rate, ui::ParamsPanel::kApplies)->text(), QString("after restart"));
  QCOMPARE(t->item(panel.rowOf("agent.clock"), ui::ParamsPanel::kRange)->text(),
           QString("lockstep | realtime"));
  // kp 2 differs from its default 1: bold.
  QVERIFY(t->item(kp, ui::ParamsPanel::kKey)->font().bold());
  QVERIFY(!t->item(rate, ui::ParamsPanel::kKey)->font().bold());
  QVERIFY(panel.findChild<QLabel*>("paramsSummary")->text().startsWith("1 different"));

  // Typed into the cell: -5 is an error in red, named, and nothing is sent.
  t->item(kp, ui::ParamsPanel::kValue)->setText("-5");
  QCOMPARE(panel.message(), QString("control.roll.kp: must be >= 0, not -5"));
  QCOMPARE(t->item(kp, ui::ParamsPanel::kValue)->background().color(), QColor(255, 156, 156));
  QVERIFY(!panel.applyLive());
  QVERIFY(sent.empty());
  // A valid edit is yellow until the agent has it; Apply live sends set_gains.
  t->item(kp, ui::ParamsPanel::kValue)->setText("2.5");
  QCOMPARE(t->item(kp, ui::ParamsPanel::kValue)->background().color(), QColor(255, 224, 138));
  t->item(rate, ui::ParamsPanel::kValue)->setText("30");
  QVERIFY(panel.message().contains("applies after restart"));
  QVERIFY(
      panel.findChild<QLabel*>("paramsSummary")->text().contains("1 live, 1 apply after restart"));
  QVERIFY(panel.applyLive());
  QCOMPARE(sent.size(), 1u);
  const auto& g = std::get<protocol::SetGainsCmd>(sent[0]);
  QCOMPARE(g.kp, 2.5);
  QCOMPARE(g.ki, 0.4);
  // The agent's next configuration has kp 2.5 (this or another station applied it): the
  // mark goes; the restart edit stays.
  panel.setAgentConfig(
      "camera: {rate_hz: 60}\ncontrol: {roll: {kp: 2.5, ki: 0.4, kd: 0.6}}\n"
      "agent: {clock: lockstep}\n");
  QCOMPARE(t->item(kp, ui::ParamsPanel::kValue)->background().style(), Qt::NoBrush);
  QCOMPARE(t->item(rate, ui::ParamsPanel::kValue)->text(), QString("30"));
  QVERIFY(t->item(rate, ui::ParamsPanel::kValue)->toolTip().contains("applies after restart"));
  // Filter: only the changed rows.
  panel.findChild<QCheckBox*>("paramsOnlyChanged")->setChecked(true);
  QVERIFY(!t->isRowHidden(kp));
  QVERIFY(!t->isRowHidden(rate));
  QVERIFY(t->isRowHidden(panel.rowOf("control.roll.ki")));
  panel.findChild<QCheckBox*>("paramsOnlyChanged")->setChecked(false);
  panel.findChild<QLineEdit*>("paramsFilter")->setText("integral");
  QVERIFY(!t->isRowHidden(panel.rowOf("control.roll.ki")));
  QVERIFY(t->isRowHidden(kp));
  panel.findChild<QLineEdit*>("paramsFilter")->clear();
  // PINGPOSE_GS_PARAMS_SCREENSHOT=FILE: the panel, to look at.
  if (const QByteArray shot = qgetenv("PINGPOSE_GS_PARAMS_SCREENSHOT"); !shot.isEmpty())
    QVERIFY(panel.grab().save(QString::fromUtf8(shot), "PNG"));
}

void ParamsGuiTest::paramsSaveAndLoadFiles() {
  ui::ParamsPanel panel([](const protocol::CommandBody&) { return std::uint64_t{1}; });
  QVERIFY(!panel.setSchema(kSchema));
  panel.setAgentConfig(kConfig);
  QTemporaryDir dir;
  QVERIFY(!panel.editValue("agent.clock", "realtime"));
  const QString path = dir.filePath("flight.yaml");
  QVERIFY(!panel.saveFile(path, true));
  std::ifstream f(path.toStdString());
  std::stringstream text;
  text << f.rdbuf();
  // Only what differs from the defaults: kp (the agent's) and the edited clock.
  QVERIFY(text.str().find("rate_hz") == std::string::npos);  // at its default
  QVERIFY(text.str().find("ki:") == std::string::npos);
  QVERIFY(text.str().find("  clock: realtime") != std::string::npos);
  QVERIFY(text.str().find("    kp: 2  # [rad/m] (live) proportional gain") != std::string::npos);
  QVERIFY(panel.message().contains("--config"));
  // Loading it into a fresh panel makes its values edits.
  ui::ParamsPanel other([](const protocol::CommandBody&) { return std::uint64_t{1}; });
  QVERIFY(!other.setSchema(kSchema));
  other.setAgentConfig("camera: {rate_hz: 60}\ncontrol: {roll: {kp: 1}}\n");
  QVERIFY(!other.loadFile(path));
  QCOMPARE(other.model().edits().size(), 2u);
  // A bad file is refused with the file and key named.
  { std::ofstream(dir.filePath("bad.yaml").toStdString()) << "control: {roll: {kq: 1}}\n"; }
  const auto e = other.loadFile(dir.filePath("bad.yaml"));
  QVERIFY(e.has_value());
  QVERIFY(other.message().contains("bad.yaml: control.roll.kq: unknown key"));
  QVERIFY(other.loadFile(dir.filePath("missing.yaml")).has_value());
  QVERIFY(other.message().contains("missing.yaml: cannot be read"));
}

void ParamsGuiTest::statisticsAndGainsAreVisibleTogether() {
  ui::MainWindow w;
  w.resize(1280, 720);
  w.show();
  QVERIFY(QTest::qWaitForWindowExposed(&w));
  auto* stats = w.findChild<QDockWidget*>("statsDock");
  auto* gains = w.findChild<QDockWidget*>("gainsDock");
  QVERIFY(stats && gains);
  // Before: Gains was a tab behind Statistics.
  QVERIFY(!w.tabifiedDockWidgets(stats).contains(gains));
  QVERIFY(!stats->visibleRegion().isEmpty());
  QVERIFY(!gains->visibleRegion().isEmpty());
  QVERIFY(w.findChild<QDockWidget*>("paramsDock") != nullptr);
}

void ParamsGuiTest::sceneShowsTheFieldOfViewAttitudeAndFrames() {
  ui::TrajectoryView view;
  view.resize(900, 420);
  view.show();
  TelemetryStore store;
  QVERIFY(view.refresh(store, true));
  QCOMPARE(view.fovPoints(true), 0);  // no pose: no vehicle, no view
  QVERIFY(view.attitudeText().isEmpty());
  protocol::StateMessage s;
  s.time_us = 1000000;
  s.flight_state = protocol::FlightState::kHovering;
  s.pose_valid = true;
  s.position_m = {1.6, 0.1, 0.8};
  s.rpy_rad = {5 * kDegToRad, -3 * kDegToRad, 3.14159265358979};
  s.setpoint_position_m = {1.6, 0, 0.8};
  s.setpoint_yaw_rad = 3.14159265358979;
  store.add(s);
  QVERIFY(view.refresh(store, true));
  QCOMPARE(view.fovPoints(true), 3);
  QCOMPARE(view.fovPoints(false), 3);
  QCOMPARE(view.attitudeText(), QString("roll 5.0°  pitch -3.0°  yaw 180°"));
  QVERIFY(view.legendText().contains("faces the pattern"));
  QVERIFY(view.legendText().contains("<b>+X</b> from the pattern into the room"));
  QVERIFY(view.legendText().contains("<b>180&deg;</b> faces the pattern"));
  // PINGPOSE_GS_SCENE_SCREENSHOT=FILE: the views, to look at.
  if (const QByteArray shot = qgetenv("PINGPOSE_GS_SCENE_SCREENSHOT"); !shot.isEmpty()) {
    view.grab();  // lays the plots out; the second grab has the replotted views
    view.refresh(store, true);
    QCoreApplication::processEvents();  // the queued replots
    QVERIFY(view.grab().save(QString::fromUtf8(shot), "PNG"));
  }
}

QTEST_MAIN(ParamsGuiTest)
#include "test_params_gui.moc"

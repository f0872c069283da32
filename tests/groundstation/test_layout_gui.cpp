// The window's layout and the states an operator must not miss (QtTest, offscreen), against
// the small agent link of test_agent.hpp on loopback and a synthetic session: 1280 x 720 and
// 1920 x 1080 show every command, Record and E-STOP without scrolling or overflow; a command's
// answer never moves the buttons; old answers go when the state moves on and never reach a
// replay; address and key errors stay until fixed; LINK LOST veils the stale views; the
// agent's failsafe reason; the pre-arm checklist; quitting while flying asks; the replay
// window fits the screen; Help; the dark palette. Waits are QTRY_* on conditions.
#include <QAction>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QScreen>
#include <QScrollArea>
#include <QStandardPaths>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTimer>
#include <QToolBar>
#include <QToolButton>
#include <QtTest>
#include <memory>

#include "commands_panel.hpp"
#include "gui_support.hpp"
#include "main_window.hpp"
#include "pingpose/protocol/auth.hpp"
#include "prearm_view.hpp"
#include "result_label.hpp"
#include "stale_overlay.hpp"
#include "test_agent.hpp"

using namespace pingpose;
using namespace pingpose::gs;
using namespace pingpose::gs::ui;

class LayoutGuiTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void init();
  void cleanup();
  void fitsALaptopScreen_data();
  void fitsALaptopScreen();
  void answersNeverMoveTheButtons();
  void oldAnswersGoWhenTheStateMovesOnAndNeverIntoAReplay();
  void addressAndKeyErrorsStayUntilFixed();
  void linkLostVeilsTheStaleViews();
  void failsafeReasonAndPreArmChecklist();
  void fromPoseCopiesThePose();
  void quittingWhileFlyingAsks();
  void replayWindowFitsTheScreen();
  void helpAboutAndShortcuts();
  void followsADarkPalette();
  void simulatorControlsOnlyForASimulatingAgent();

 private:
  template <class T>
  static T* child(QObject& w, const char* name) {
    return test::child<T>(w, name);
  }
  std::unique_ptr<MainWindow> window(int width = 1280, int height = 720) {
    MainWindowOptions o;
    o.address = QString("127.0.0.1:%1").arg(agent_->port());
    o.key_path = key_path_;
    o.connect = true;
    auto w = std::make_unique<MainWindow>(o);
    w->setConfirmFunction([this](const QString& title, const QString& text) {
      prompts_ << title;
      prompt_texts_ << text;
      return answer_;
    });
    w->resize(width, height);
    w->show();
    return w;
  }
  // Inside the window and not scrolled out of its panel: the operator sees it as it is.
  static bool shownWhole(MainWindow& w, QWidget* widget) {
    if (!widget->isVisible()) return false;
    const QRect in_window(widget->mapTo(&w, QPoint(0, 0)), widget->size());
    if (!w.rect().contains(in_window)) return false;
    for (QWidget* p = widget->parentWidget(); p; p = p->parentWidget())
      if (auto* area = qobject_cast<QScrollArea*>(p)) {
        const QRect in_view(widget->mapTo(area->viewport(), QPoint(0, 0)), widget->size());
        if (!area->viewport()->rect().contains(in_view)) return false;
      }
    return true;
  }
  void sendState() {
    protocol::StateMessage s;
    s.time_us = ++tick_ * 20000;
    s.flight_state = agent_->handler().state();
    s.pose_valid = pose_valid_;
    s.confidence = pose_valid_ ? 0.9 : 0.0;
    s.position_m = {1.7, 0.1, 0.75};
    s.rpy_rad = {0, 0, 3.0};
    s.setpoint_position_m = {1.6, 0.0, 0.8};
    s.setpoint_yaw_rad = 3.14159265;
    agent_->link().sendState(s);
  }

  QTemporaryDir dir_;
  QString key_path_, session_path_;
  std::unique_ptr<test::TestAgent> agent_;
  QTimer telemetry_;
  std::uint64_t tick_ = 0;
  bool pose_valid_ = true;
  bool answer_ = true;
  QStringList prompts_, prompt_texts_;
};

void LayoutGuiTest::initTestCase() {
  QStandardPaths::setTestModeEnabled(true);  // QSettings away from the user's
  QVERIFY(dir_.isValid());
  key_path_ = dir_.filePath("agent.key");
  QVERIFY(protocol::loadOrCreateKeyFile(key_path_.toStdString()).ok());
  connect(&telemetry_, &QTimer::timeout, this, [this] {
    if (agent_) sendState();
  });
  session_path_ = dir_.filePath("synthetic.ppsession");
  QVERIFY(test::writeSyntheticSessionFile(session_path_, 20));
}

void LayoutGuiTest::init() {
  auto key = protocol::loadOrCreateKeyFile(key_path_.toStdString());
  QVERIFY(key.ok());
  agent_ = std::make_unique<test::TestAgent>(key.value());
  pose_valid_ = true;
  answer_ = true;
  prompts_.clear();
  prompt_texts_.clear();
  telemetry_.start(20);
}

void LayoutGuiTest::cleanup() {
  telemetry_.stop();
  agent_.reset();
}

void LayoutGuiTest::fitsALaptopScreen_data() {
  QTest::addColumn<int>("width");
  QTest::addColumn<int>("height");
  QTest::newRow("1280x720") << 1280 << 720;
  QTest::newRow("1920x1080") << 1920 << 1080;
}

void LayoutGuiTest::fitsALaptopScreen() {
  QFETCH(int, width);
  QFETCH(int, height);
  auto w = window(width, height);
  QTRY_VERIFY_WITH_TIMEOUT(w->session().store().size() > 10, 3000);
  w->onFrame();
  QCOMPARE(w->size(), QSize(width, height));  // its minimum does not make it larger
  // Nothing of the toolbar in an overflow menu: Record and the note box are there.
  auto* bar = child<QToolBar>(*w, "connectionToolBar");
  for (QToolButton* b : bar->findChildren<QToolButton*>("qt_toolbar_ext_button"))
    QVERIFY2(!b->isVisible(), "the toolbar overflows");
  for (const char* name : {"recordButton", "noteEdit", "estopButton", "connectButton"})
    QVERIFY2(shownWhole(*w, child<QWidget>(*w, name)), name);
  // Every command and the whole set-point editor, without scrolling, and no dock over them.
  for (const char* name :
       {"armButton", "disarmButton", "takeOffButton", "takeOffHeight", "landButton", "holdButton",
        "resetButton", "setpointX", "setpointY", "setpointZ", "setpointYaw", "setpointButton",
        "setpointFromCurrentButton", "setpointFromPoseButton", "status_set_setpoint"})
    QVERIFY2(shownWhole(*w, child<QWidget>(*w, name)), name);
  const QRect commands = child<QDockWidget>(*w, "commandsDock")->geometry();
  for (const char* dock : {"eventsDock", "statsDock", "gainsDock"}) {
    auto* d = child<QDockWidget>(*w, dock);
    QVERIFY2(!d->isVisible() || !d->geometry().intersects(commands), dock);
  }
  QVERIFY(shownWhole(*w, child<QWidget>(*w, "flightStateLabel")));
  QVERIFY(shownWhole(*w, child<QWidget>(*w, "prearmView")));
  // The views keep a useful size.
  QVERIFY2(child<QWidget>(*w, "plotsView")->height() >= 250,
           qPrintable(QString::number(child<QWidget>(*w, "plotsView")->height())));
  QVERIFY(child<QWidget>(*w, "plotsView")->width() >= 400);
  QVERIFY(child<QWidget>(*w, "eventLog")->height() >= 80);
  if (const QByteArray shots = qgetenv("PINGPOSE_GS_LAYOUT_SCREENSHOTS"); !shots.isEmpty())
    QVERIFY(w->grab().save(
        QString("%1/layout-%2x%3.png").arg(QString::fromUtf8(shots)).arg(width).arg(height)));
}

void LayoutGuiTest::answersNeverMoveTheButtons() {
  auto w = window();
  QTRY_VERIFY_WITH_TIMEOUT(w->session().store().size() > 10, 3000);
  w->onFrame();
  const char* buttons[] = {"armButton",  "disarmButton", "takeOffButton", "landButton",
                           "holdButton", "resetButton",  "setpointX",     "setpointButton"};
  std::map<std::string, QRect> before;
  for (const char* b : buttons)
    before[b] =
        QRect(child<QWidget>(*w, b)->mapTo(w.get(), QPoint(0, 0)), child<QWidget>(*w, b)->size());
  auto* arm_status = child<ResultLabel>(*w, "status_arm");
  const int label_height = arm_status->height();
  const std::string reason =
      "arm refused: the autopilot says: PreArm: Gyros inconsistent, PreArm: Compass not "
      "calibrated, PreArm: Battery below minimum arming voltage, and the link to the autopilot "
      "reports a heartbeat gap of 2.3 s";
  agent_->handler().setRejection(protocol::CommandKind::kArm, reason);
  agent_->handler().setRejection(protocol::CommandKind::kSetSetpoint, reason);
  QTest::mouseClick(child<QPushButton>(*w, "armButton"), Qt::LeftButton);
  QTest::mouseClick(child<QPushButton>(*w, "setpointButton"), Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(arm_status->fullText().startsWith("rejected"), 3000);
  QTRY_VERIFY_WITH_TIMEOUT(
      child<ResultLabel>(*w, "status_set_setpoint")->fullText().startsWith("rejected"), 3000);
  QCoreApplication::processEvents();  // the layout runs
  for (const char* b : buttons) {
    const QRect now(child<QWidget>(*w, b)->mapTo(w.get(), QPoint(0, 0)),
                    child<QWidget>(*w, b)->size());
    QVERIFY2(now == before[b], b);
  }
  QCOMPARE(arm_status->height(), label_height);
  // The whole answer is one hover away.
  QVERIFY(arm_status->toolTip().contains("heartbeat gap of 2.3 s"));
  QVERIFY(arm_status->fullText().contains("heartbeat gap of 2.3 s"));
}

void LayoutGuiTest::oldAnswersGoWhenTheStateMovesOnAndNeverIntoAReplay() {
  auto w = window();
  QTRY_VERIFY_WITH_TIMEOUT(w->session().store().size() > 10, 3000);
  auto* arm = child<ResultLabel>(*w, "status_arm");
  auto* take_off = child<ResultLabel>(*w, "status_take_off");
  QTest::mouseClick(child<QPushButton>(*w, "armButton"), Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(arm->fullText().startsWith("accepted"), 3000);
  // The change to armed that the command caused does not clear its answer.
  QTRY_VERIFY_WITH_TIMEOUT(w->session().flightState() == protocol::FlightState::kArmed, 3000);
  w->onFrame();
  QVERIFY(arm->fullText().startsWith("accepted"));
  // More than kResultKeptAfterChangeS of agent time later the state moves on (take-off):
  // "arm: accepted" is history.
  const std::uint64_t armed_at = w->session().store().latest()->time_us;
  QTRY_VERIFY_WITH_TIMEOUT(w->session().store().latest()->time_us > armed_at + 1'200'000, 4000);
  QTest::mouseClick(child<QPushButton>(*w, "takeOffButton"), Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(w->session().flightState() == protocol::FlightState::kHovering, 3000);
  QTRY_VERIFY_WITH_TIMEOUT(arm->fullText().isEmpty(), 3000);
  QVERIFY(!take_off->fullText().isEmpty());  // the answer that is current stays

  // A replay starts with no answers of the live session.
  QVERIFY(w->openSession(session_path_));
  w->onFrame();
  QVERIFY2(take_off->fullText().isEmpty(), qPrintable(take_off->fullText()));
  QVERIFY(arm->fullText().isEmpty());
}

void LayoutGuiTest::addressAndKeyErrorsStayUntilFixed() {
  MainWindow w;
  w.resize(1280, 720);
  w.show();
  auto* banner = child<QLabel>(w, "linkDiagnosisLabel");
  QVERIFY(!w.connectToAgent("no-port-here:", key_path_));
  for (int i = 0; i < 100; ++i) w.onFrame();  // frames (and status updates) go by
  QVERIFY(banner->isVisible());
  QVERIFY2(banner->text().contains("not HOST:PORT"), qPrintable(banner->text()));
  // A key file that cannot be read is named and stays too.
  QVERIFY(!w.connectToAgent(QString("127.0.0.1:%1").arg(agent_->port()), dir_.path()));
  for (int i = 0; i < 100; ++i) w.onFrame();
  QVERIFY(banner->isVisible());
  QVERIFY2(banner->text().contains(dir_.path()), qPrintable(banner->text()));
  const QString error = w.connectionError(), shown = banner->text();
  QCOMPARE(shown, error);
  // Fixed: the link starts and comes up; the banner goes.
  QVERIFY(w.connectToAgent(QString("127.0.0.1:%1").arg(agent_->port()), key_path_));
  QVERIFY(w.connectionError().isEmpty());
  QTRY_VERIFY_WITH_TIMEOUT(!banner->isVisible(), 3000);
}

void LayoutGuiTest::linkLostVeilsTheStaleViews() {
  auto w = window();
  agent_->handler().setState(protocol::FlightState::kHovering);
  QTRY_VERIFY_WITH_TIMEOUT(child<QLabel>(*w, "flightStateLabel")->text().startsWith("HOVERING"),
                           3000);
  const auto overlays = w->findChildren<StaleOverlay*>("staleOverlay");
  QCOMPARE(overlays.size(), 3);
  for (auto* o : overlays) QVERIFY(!o->stale());
  telemetry_.stop();  // the agent falls silent
  QTRY_VERIFY_WITH_TIMEOUT(w->session().link().state == LinkStatus::State::kLost, 4000);
  QTRY_VERIFY_WITH_TIMEOUT(child<QLabel>(*w, "flightStateLabel")->text().contains("stale"), 2000);
  for (auto* o : overlays) {
    QVERIFY(o->stale());
    QCOMPARE(o->geometry(), o->parentWidget()->rect());  // the whole view
  }
  QVERIFY(child<QLabel>(*w, "flightStateLabel")->styleSheet().contains("#888888"));
  QCOMPARE(w->prearm()->checklist().check("link")->value, std::string("LINK LOST"));
  telemetry_.start(20);
  QTRY_VERIFY_WITH_TIMEOUT(!overlays.front()->stale(), 4000);
  QVERIFY(!child<QLabel>(*w, "flightStateLabel")->text().contains("stale"));
}

void LayoutGuiTest::failsafeReasonAndPreArmChecklist() {
  auto w = window();
  auto* pose = child<QLabel>(*w, "prearm_pose");
  QTRY_VERIFY_WITH_TIMEOUT(pose->text() == "Pose: found, confidence 0.90", 3000);
  QVERIFY(w->prearm()->checklist().ready);
  pose_valid_ = false;
  QTRY_VERIFY_WITH_TIMEOUT(pose->text() == "Pose: pattern not found", 3000);
  QVERIFY(!w->prearm()->checklist().ready);
  // Arm still asks, and says what is not ready.
  answer_ = false;
  QTest::mouseClick(child<QPushButton>(*w, "armButton"), Qt::LeftButton);
  QCOMPARE(prompts_.last(), QString("Arm"));
  QVERIFY2(prompt_texts_.last().contains("Pose: pattern not found"),
           qPrintable(prompt_texts_.last()));

  // A failsafe with the agent's reason beside the state.
  auto* reason = child<QLabel>(*w, "stateReasonLabel");
  QVERIFY(reason->isHidden());
  agent_->handler().setState(protocol::FlightState::kFailsafe);
  agent_->link().sendEvent({tick_ * 20000, protocol::Severity::kWarning,
                            "flight state hovering -> failsafe (failsafe: pose lost, level "
                            "descent)"});
  QTRY_VERIFY_WITH_TIMEOUT(reason->isVisible(), 3000);
  QCOMPARE(reason->text(), QString("failsafe: pose lost, level descent"));
  QVERIFY(child<QLabel>(*w, "flightStateLabel")->text().startsWith("FAILSAFE"));
  agent_->handler().setState(protocol::FlightState::kLanded);
  agent_->link().sendEvent(
      {tick_ * 20000, protocol::Severity::kInfo,
       "flight state failsafe -> landed (failsafe descent time over: motors cut)"});
  QTRY_VERIFY_WITH_TIMEOUT(reason->isHidden(), 3000);
}

void LayoutGuiTest::fromPoseCopiesThePose() {
  auto w = window();
  QTRY_VERIFY_WITH_TIMEOUT(w->session().store().size() > 10, 3000);
  w->onFrame();
  QTest::mouseClick(child<QPushButton>(*w, "setpointFromPoseButton"), Qt::LeftButton);
  QCOMPARE(child<QDoubleSpinBox>(*w, "setpointX")->value(), 1.7);
  QCOMPARE(child<QDoubleSpinBox>(*w, "setpointY")->value(), 0.1);
  QCOMPARE(child<QDoubleSpinBox>(*w, "setpointZ")->value(), 0.75);
  QCOMPARE(child<QDoubleSpinBox>(*w, "setpointYaw")->value(), 171.9);  // 3.0 rad, 0.1 deg
  QTest::mouseClick(child<QPushButton>(*w, "setpointFromCurrentButton"), Qt::LeftButton);
  QCOMPARE(child<QDoubleSpinBox>(*w, "setpointX")->value(), 1.6);
  QCOMPARE(child<QDoubleSpinBox>(*w, "setpointYaw")->value(), 180.0);
  QCOMPARE(child<QPushButton>(*w, "setpointFromCurrentButton")->text(), QString("From set-point"));
}

void LayoutGuiTest::quittingWhileFlyingAsks() {
  auto w = window();
  agent_->handler().setState(protocol::FlightState::kHovering);
  QTRY_VERIFY_WITH_TIMEOUT(w->session().flightState() == protocol::FlightState::kHovering, 3000);
  answer_ = false;
  QVERIFY(!w->close());
  QVERIFY(w->isVisible());
  QCOMPARE(prompts_, QStringList{"Quit"});
  QVERIFY(prompt_texts_.last().contains("HOVERING"));
  answer_ = true;
  QVERIFY(w->close());
  // On the ground it closes without asking.
  auto idle = window();
  agent_->handler().setState(protocol::FlightState::kIdle);
  QTRY_VERIFY_WITH_TIMEOUT(idle->session().flightState() == protocol::FlightState::kIdle, 3000);
  prompts_.clear();
  QVERIFY(idle->close());
  QVERIFY(prompts_.isEmpty());
}

void LayoutGuiTest::replayWindowFitsTheScreen() {
  MainWindow w;
  const QRect avail = w.screen()->availableGeometry();
  w.resize(std::min(1280, avail.width()), avail.height());
  w.show();
  QVERIFY(QTest::qWaitForWindowExposed(&w));
  QVERIFY(w.openSession(session_path_));
  QVERIFY(child<QToolBar>(w, "replayToolBar")->isVisible());
  QCoreApplication::processEvents();
  QCoreApplication::processEvents();
  QVERIFY2(w.frameGeometry().height() <= avail.height(),
           qPrintable(QString("%1 > %2").arg(w.frameGeometry().height()).arg(avail.height())));
  // And an existing export is not written over without being asked.
  const QString existing = dir_.filePath("existing.mcap");
  {
    QFile f(existing);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("keep");
  }
  ExportRunner* runner = w.exportSession(ExportKind::kMcap, existing);
  QVERIFY(runner);
  QTRY_VERIFY(w.lastExport().has_value());
  QVERIFY(!w.lastExport()->ok);
  QVERIFY2(w.lastExport()->message.contains("exists: not overwritten"),
           qPrintable(w.lastExport()->message));
  QCOMPARE(QFileInfo(existing).size(), 4);
}

void LayoutGuiTest::helpAboutAndShortcuts() {
  auto w = window();
  QTRY_VERIFY_WITH_TIMEOUT(w->session().link().session_id.has_value(), 3000);
  child<QAction>(*w, "aboutAction")->trigger();
  auto* about = child<QMessageBox>(*w, "aboutDialog");
  QVERIFY(about->isVisible());
  QVERIFY(!about->isModal());  // the window (and E-STOP) keep working behind it
  const QString text = about->text();
  for (const QString& part :
       {QString("pingpose-gs 0.1.0"), QString(qVersion()),
        QString("link protocol</td><td>version 2"), QString("QCustomPlot"),
        QString("session files</td><td>format version 1"), QString("configuration version")})
    QVERIFY2(text.contains(part), qPrintable(part + " not in " + text));
  about->close();
  child<QAction>(*w, "shortcutsAction")->trigger();
  const QString keys = child<QMessageBox>(*w, "shortcutsDialog")->text();
  for (const QString& part :
       {QString("F12, Ctrl+Space"), QString("Emergency stop"), QString("Ctrl+R"), QString("Record"),
        QString("Ctrl+O"), QString("Open session"), QString("Ctrl+Q")})
    QVERIFY2(keys.contains(part), qPrintable(part + " not in " + keys));
}

void LayoutGuiTest::followsADarkPalette() {
  const QPalette light = QApplication::palette();
  QPalette dark;
  dark.setColor(QPalette::Window, QColor(40, 40, 42));
  dark.setColor(QPalette::WindowText, QColor(230, 230, 230));
  dark.setColor(QPalette::Base, QColor(30, 30, 32));
  dark.setColor(QPalette::Text, QColor(235, 235, 235));
  dark.setColor(QPalette::Button, QColor(55, 55, 58));
  dark.setColor(QPalette::ButtonText, QColor(230, 230, 230));
  auto w = window();
  QTRY_VERIFY_WITH_TIMEOUT(w->session().link().state == LinkStatus::State::kConnected, 3000);
  auto* log = child<QTableWidget>(*w, "eventLog");
  QTRY_VERIFY_WITH_TIMEOUT(log->rowCount() > 0, 3000);  // "link up", info
  QApplication::setPalette(dark);
  QCoreApplication::processEvents();
  w->onFrame();
  QVERIFY(log->rowCount() > 0);
  // Info rows in the palette's text colour: light on the dark base.
  QCOMPARE(log->item(0, 2)->foreground().color(), QColor(235, 235, 235));
  QApplication::setPalette(light);
  QCoreApplication::processEvents();
  w->onFrame();
  QCOMPARE(log->item(0, 2)->foreground().color(), light.color(QPalette::Text));
}

void LayoutGuiTest::simulatorControlsOnlyForASimulatingAgent() {
  auto w = window();
  QTRY_VERIFY_WITH_TIMEOUT(w->session().link().state == LinkStatus::State::kConnected, 3000);
  w->onFrame();
  auto* place = child<QPushButton>(*w, "sim_place");
  QVERIFY(!place->isEnabled());  // a real vehicle: nothing to place
  QCOMPARE(child<QLabel>(*w, "simNote")->text(),
           QString("The agent flies a real vehicle: no simulator."));
  agent_->setSimulating(true);
  agent_->heartbeat();
  QTRY_VERIFY_WITH_TIMEOUT(place->isEnabled(), 3000);
  child<QDoubleSpinBox>(*w, "simPlaceX")->setValue(2.0);
  child<QDoubleSpinBox>(*w, "simPlaceYaw")->setValue(90);
  QTest::mouseClick(place, Qt::LeftButton);
  auto* status = child<ResultLabel>(*w, "simStatus_place");
  QTRY_VERIFY_WITH_TIMEOUT(status->fullText().startsWith("accepted"), 3000);
  const CommandRecord* r = w->session().commands().latest(protocol::CommandKind::kSimulator);
  QVERIFY(r);
  QCOMPARE(QString::fromStdString(r->description),
           QString("simulator place (2.00, 0.00) m, yaw 90.0 deg"));
  QTest::mouseClick(child<QPushButton>(*w, "sim_gust"), Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(
      child<ResultLabel>(*w, "simStatus_gust")->fullText().startsWith("accepted"), 3000);
  QCOMPARE(QString::fromStdString(
               w->session().commands().latest(protocol::CommandKind::kSimulator)->description),
           QString("simulator gust 2.0 m/s towards 90 deg, 1.5 s"));
  agent_->handler().setRejection(protocol::CommandKind::kSimulator,
                                 "simulator: no simulator behind this agent (vehicle.type none)");
  QTest::mouseClick(child<QPushButton>(*w, "sim_wind_off"), Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(
      child<ResultLabel>(*w, "simStatus_wind_off")->fullText().contains("no simulator behind"),
      3000);
}

QTEST_MAIN(LayoutGuiTest)
#include "test_layout_gui.moc"

// The plot workspace and the log browser (QtTest, offscreen, no agent; issue 16 sections 1
// and 5): fields dragged from the tree onto plots, plots added, split and removed, XY plots,
// the cursor synced across plots with values, event and command marks, layouts saved and
// restored, yaw unwrapped, legends beside the data and axis titles that fit (also in the
// fixed plots, where "confidence" and "y [m]" were clipped and the yaw was a band); the log
// browser, replay seeking by a double-clicked event, folded events, and a compared run.
// PINGPOSE_GS_WORKSPACE_SCREENSHOT=FILE saves the window with the workspace (FILE) and at
// 1920 x 1080 (FILE-1080.png).
#include <qcustomplot.h>

#include <QPushButton>
#include <QStandardPaths>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTreeWidget>
#include <QtTest>
#include <cmath>

#include "log_browser.hpp"
#include "main_window.hpp"
#include "pingpose/common/transforms.hpp"
#include "pingpose/gs/plot_fields.hpp"
#include "pingpose/session/synthetic.hpp"
#include "plot_style.hpp"
#include "plot_workspace.hpp"
#include "plots_view.hpp"

using namespace pingpose;
using namespace pingpose::gs;
using namespace pingpose::gs::ui;

namespace {

// 40 s at 60 Hz hovering at yaw 180 deg (noise across +-180), with events and a command.
void fill(GroundSession& gs, std::uint64_t first = 0, std::uint64_t n = 2400) {
  for (std::uint64_t i = first; i < first + n; ++i) {
    const double t = static_cast<double>(i) / 60.0;
    protocol::StateMessage s;
    s.time_us = 1'000'000 + i * 16667;
    s.flight_state = i < 300 ? protocol::FlightState::kTakingOff : protocol::FlightState::kHovering;
    s.pose_valid = s.markers_valid = true;
    s.confidence = 0.9 + 0.05 * std::sin(t);
    s.position_m = {1.6 + 0.1 * std::sin(0.5 * t), 0.1 * std::cos(0.5 * t), 0.8};
    s.rpy_rad = {0.01, -0.01, wrapAngle(kPi + 0.03 * std::sin(3.0 * t))};
    s.setpoint_position_m = {1.6, 0, 0.8};
    s.setpoint_yaw_rad = kPi;
    s.markers_px = {{{300, 200}, {320, 230}, {340, 200}, {350, 260}}};
    gs.ingest(s);
    if (i % 600 == 100)
      gs.ingest(protocol::Event{s.time_us, protocol::Severity::kWarning, "pattern lost"});
    if (i % 600 == 130)
      gs.ingest(protocol::Event{s.time_us, protocol::Severity::kInfo, "pattern found"});
    if (i == first + 1200) {
      CommandUpdate u;
      u.ticket = 1;
      u.kind = protocol::CommandKind::kSetSetpoint;
      u.description = "set_setpoint 1.60 0.00 0.80 yaw 180";
      gs.ingest(u);
    }
  }
}

QString writeSession(const QString& path, double duration_s, std::uint64_t seed) {
  session::SessionWriterConfig wc;
  wc.background_flush = false;
  wc.sync_on_close = false;
  auto writer = session::SessionWriter::create(path.toStdString(), wc);
  if (!writer) return QString::fromStdString(writer.error());
  session::SyntheticSessionConfig sc;
  sc.duration_s = duration_s;
  sc.thumbnail_rate_hz = 1;
  sc.seed = seed;
  auto counts = session::writeSyntheticSession(*writer.value(), sc);
  writer.value()->close();
  return counts ? QString() : QString::fromStdString(counts.error());
}

void dropOn(QWidget* target, QMimeData* mime) {
  const QPoint at = target->rect().center();
  QDragEnterEvent enter(at, Qt::CopyAction, mime, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(target, &enter);
  QVERIFY(enter.isAccepted());
  QDropEvent drop(at, Qt::CopyAction, mime, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(target, &drop);
  QVERIFY(drop.isAccepted());
}

QModelIndex treeIndexOf(QTreeWidget* tree, const QString& key) {
  for (QTreeWidgetItemIterator it(tree); *it; ++it)
    if ((*it)->data(0, Qt::UserRole).toString() == key) return tree->indexFromItem(*it);
  return {};
}

}  // namespace

class PlotsGuiTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
  void treeOffersEveryFieldAndDragDropsOne();
  void plotsAreAddedSplitAndRemovedAndXYPlotsDrawn();
  void cursorIsSyncedAcrossPlotsWithValues();
  void eventsAndCommandsAreMarkedOnTheTimeAxis();
  void layoutsAreSavedAndRestored();
  void fixedPlotsShowYawUnwrapped();
  void legendsBesideTheDataAndTitlesNotClipped();
  void logBrowserOpensAndComparesRuns();
  void workspaceNeedsNoMoreRoomThanThePlots();
  void replayedEventsFoldAndDoubleClickSeeks();
};

void PlotsGuiTest::treeOffersEveryFieldAndDragDropsOne() {
  PlotWorkspace w;
  w.resize(1200, 700);
  w.show();
  int leaves = 0;
  for (QTreeWidgetItemIterator it(w.fieldTree()); *it; ++it)
    leaves += (*it)->data(0, Qt::UserRole).toString().isEmpty() ? 0 : 1;
  QCOMPARE(leaves, static_cast<int>(plotFields().size()));
  for (const char* key : {"markers_px.L.u", "pid.thrust.i", "autopilot.battery_voltage",
                          "timing_us.total", "derived.yaw_error", "confidence"})
    QVERIFY2(treeIndexOf(w.fieldTree(), key).isValid(), key);

  // The tree's own drag data, dropped on plot 0 (the event path of a real drop).
  const QModelIndex index = treeIndexOf(w.fieldTree(), "pid.thrust.output");
  std::unique_ptr<QMimeData> mime(w.fieldTree()->model()->mimeData({index}));
  QVERIFY(mime && mime->hasFormat(kFieldMimeType));
  dropOn(w.plot(0), mime.get());
  const auto& fields = w.plotLayout().rows[0][0].fields;
  QVERIFY(std::find(fields.begin(), fields.end(), "pid.thrust.output") != fields.end());
  GroundSession gs;
  fill(gs);
  w.refresh(gs, true);
  QVERIFY(w.legendTexts(0).contains("pid.thrust.output"));
  // Something that is not a field is refused.
  QMimeData other;
  other.setText("position.x");
  QDragEnterEvent enter(QPoint(5, 5), Qt::CopyAction, &other, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(w.plot(0), &enter);
  QVERIFY(!enter.isAccepted());
  QVERIFY(!w.dropField(0, "no.such.field"));
}

void PlotsGuiTest::plotsAreAddedSplitAndRemovedAndXYPlotsDrawn() {
  PlotWorkspace w;
  w.resize(1200, 800);
  w.show();
  const int n = w.plotCount();
  QCOMPARE(n, defaultPlotLayout().plotCount());
  w.selectPlot(0);
  w.findChild<QPushButton*>("splitRightButton")->click();
  QCOMPARE(w.plotCount(), n + 1);
  QCOMPARE(w.plotLayout().rows[0].size(), 3u);
  QCOMPARE(w.selectedPlot(), 1);
  w.findChild<QPushButton*>("splitBelowButton")->click();
  QCOMPARE(w.plotLayout().rows.size(), defaultPlotLayout().rows.size() + 1);
  w.findChild<QPushButton*>("removePlotButton")->click();
  w.selectPlot(1);
  w.findChild<QPushButton*>("removePlotButton")->click();
  QCOMPARE(w.plotLayout(), defaultPlotLayout());

  // An XY plot: error against range.
  w.findChild<QPushButton*>("addXYPlotButton")->click();
  const int xy = w.plotCount() - 1;
  QCOMPARE(w.selectedPlot(), xy);
  QVERIFY(w.dropField(xy, "derived.range_xy"));
  QVERIFY(w.dropField(xy, "derived.error_norm"));
  QCOMPARE(QString::fromStdString(w.plotLayout().rows.back()[0].x), QString("derived.range_xy"));
  GroundSession gs;
  fill(gs);
  w.refresh(gs, true);
  w.replotNow();  // the equal scale needs the axis rect's size of a laid-out plot
  w.refresh(gs, true);
  w.replotNow();
  auto* curve = qobject_cast<QCPCurve*>(w.plot(xy)->plottable(1));
  QVERIFY(curve);
  QVERIFY(std::abs(curve->dataCount() - 30 * 60) <= 1);  // the 30 s window, every sample
  // The default trajectory plot x-y has equal scales.
  QCustomPlot* traj = w.plot(4);
  const double sx = traj->xAxis->range().size() / traj->axisRect()->width();
  const double sy = traj->yAxis->range().size() / traj->axisRect()->height();
  QVERIFY2(std::abs(sx / sy - 1) < 0.02, qPrintable(QString("%1 vs %2").arg(sx).arg(sy)));
}

void PlotsGuiTest::cursorIsSyncedAcrossPlotsWithValues() {
  PlotWorkspace w;
  w.resize(1200, 800);
  w.show();
  GroundSession gs;
  fill(gs);
  w.refresh(gs, true);
  w.replotNow();
  QSignalSpy moved(&w, &PlotWorkspace::cursorMoved);
  // A click in plot 1 (y) puts the cursor there, on every plot.
  QCustomPlot* p1 = w.plot(1);
  const double t = 30.0;
  const QPoint at(static_cast<int>(p1->xAxis->coordToPixel(t)), p1->axisRect()->center().y());
  QTest::mousePress(p1, Qt::LeftButton, Qt::NoModifier, at);
  QCOMPARE(moved.count(), 1);
  QVERIFY(w.cursorTime());
  QVERIFY(std::abs(*w.cursorTime() - t) < 0.1);
  w.refresh(gs);
  const TelemetryStore& store = gs.store();
  const std::size_t i = store.lowerBound(*w.cursorTime()) - 1;
  const QStringList x = w.legendTexts(0);
  QVERIFY2(x[0].startsWith("position.x = "), qPrintable(x.join('|')));
  QCOMPARE(x[0], QString("position.x = %1 m").arg(store.value(Series::kX, i), 0, 'g', 4));
  QVERIFY(w.legendTexts(2)[0].startsWith("position.z = "));
  QVERIFY(w.legendTexts(3)[0].startsWith("yaw_unwrapped = 1"));  // about 180, not -180
  QVERIFY(w.legendTexts(4)[0].contains(" at "));  // the XY plot's point at the cursor
  QVERIFY(w.legendTexts(5)[0].startsWith("confidence = "));
  for (int n : {0, 1, 2, 3, 5}) {
    auto* line = qobject_cast<QCPItemStraightLine*>(w.plot(n)->item(0));
    QVERIFY(line && line->visible());
    QCOMPARE(line->point1->coords().x(), *w.cursorTime());
  }
}

void PlotsGuiTest::eventsAndCommandsAreMarkedOnTheTimeAxis() {
  PlotWorkspace w;
  w.resize(1000, 700);
  w.show();
  w.setWindowSeconds(0);  // the whole session: 4 lost, 4 found, 1 command
  GroundSession gs;
  fill(gs);
  w.refresh(gs, true);
  QCOMPARE(w.markerCount(0), 9);
  // Lost at 2.67, 12.67, 22.67, 32.67 s, found 0.5 s later, the command at 21.0 s.
  w.setWindowSeconds(10);  // the last 10 s: 31.0 .. 41.0 s
  w.refresh(gs);
  QCOMPARE(w.markerCount(0), 2);
  w.setWindowSeconds(30);  // 11.0 .. 41.0 s
  w.refresh(gs);
  QCOMPARE(w.markerCount(0), 7);
}

void PlotsGuiTest::layoutsAreSavedAndRestored() {
  QTemporaryDir dir;
  PlotWorkspace a;
  a.dropField(5, "timing_us.total");
  a.setWindowSeconds(600);
  a.selectPlot(0);
  a.splitSelected(SplitDirection::kBelow);
  const QString path = dir.filePath("layout.yaml");
  QString error;
  QVERIFY2(a.saveLayout(path, &error), qPrintable(error));
  PlotWorkspace b;
  QVERIFY2(b.loadLayout(path, &error), qPrintable(error));
  QCOMPARE(b.plotLayout(), a.plotLayout());
  QCOMPARE(b.plotCount(), a.plotCount());
  QCOMPARE(b.windowSeconds(), 600.0);
  // A bad file names itself and the key; the layout stays.
  QFile bad(dir.filePath("bad.yaml"));
  QVERIFY(bad.open(QIODevice::WriteOnly));
  bad.write(
      "format: pingpose-plot-layout\nversion: 1\nrows:\n  - - kind: time\n      fields: "
      "[posiiton.x]\n");
  bad.close();
  QVERIFY(!b.loadLayout(bad.fileName(), &error));
  QCOMPARE(error, bad.fileName() + ": rows[0][0].fields[0]: unknown field 'posiiton.x'");
  QCOMPARE(b.plotLayout(), a.plotLayout());
  // The window keeps the workspace's layout for the next start.
  {
    MainWindow w1;
    w1.workspace()->setPlotLayout(defaultPlotLayout());
    w1.workspace()->dropField(0, "velocity.x");
  }
  MainWindow w2;
  QCOMPARE(w2.workspace()->plotLayout().rows[0][0].fields.back(), std::string("velocity.x"));
}

void PlotsGuiTest::fixedPlotsShowYawUnwrapped() {
  // Today's defect: at the default heading of 180 deg the yaw plot is a band of +-180 deg.
  PlotsView v;
  v.resize(1000, 700);
  v.show();
  v.showTab(1);
  GroundSession gs;
  fill(gs);
  v.refresh(gs.store(), true);
  QCustomPlot* yaw = v.plotAt(1, 2);
  QCOMPARE(yaw->yAxis->label(), QString("yaw [deg]"));
  QVERIFY2(yaw->yAxis->range().size() < 10,
           qPrintable(QString("yaw axis spans %1 deg").arg(yaw->yAxis->range().size())));
  QVERIFY(std::abs(yaw->yAxis->range().center() - 180) < 5 ||
          std::abs(yaw->yAxis->range().center() + 180) < 5);
}

void PlotsGuiTest::legendsBesideTheDataAndTitlesNotClipped() {
  // Today's defects: "confidence" and "y [m]" clipped, legends over the newest data. At the
  // height the plots get in a 1280 x 720 window.
  PlotsView v;
  v.resize(900, 430);
  v.show();
  GroundSession gs;
  fill(gs);
  for (int tab = 0; tab < v.tabCount(); ++tab) {
    v.showTab(tab);
    v.refresh(gs.store(), true);
    QTest::qWait(0);
    v.replotNow();
    for (int i = 0; i < v.visiblePlotCount(); ++i) {
      QCustomPlot* p = v.plotAt(tab, i);
      const QString why = axisTitleClipping(p);
      QVERIFY2(why.isEmpty(), qPrintable(QString("tab %1 plot %2: %3").arg(tab).arg(i).arg(why)));
      QVERIFY2(legendOutsideData(p), qPrintable(p->yAxis->label()));
    }
  }
  PlotWorkspace w;
  w.resize(1000, 600);
  w.show();
  w.refresh(gs, true);
  w.replotNow();
  for (int i = 0; i < w.plotCount(); ++i) {
    QVERIFY2(axisTitleClipping(w.plot(i)).isEmpty(), qPrintable(axisTitleClipping(w.plot(i))));
    QVERIFY(legendOutsideData(w.plot(i)));
  }
}

void PlotsGuiTest::workspaceNeedsNoMoreRoomThanThePlots() {
  // The tab beside the fixed plots must not make the window wider or higher than they do.
  MainWindow w;
  w.show();
  const QSize plots = w.plots()->minimumSizeHint(), ws = w.workspace()->minimumSizeHint();
  const QString sizes = QString("workspace %1 x %2, plots %3 x %4, window %5 x %6")
                            .arg(ws.width())
                            .arg(ws.height())
                            .arg(plots.width())
                            .arg(plots.height())
                            .arg(w.minimumSizeHint().width())
                            .arg(w.minimumSizeHint().height());
  QVERIFY2(ws.width() <= plots.width() && ws.height() <= plots.height(), qPrintable(sizes));
}

void PlotsGuiTest::logBrowserOpensAndComparesRuns() {
  QTemporaryDir sessions, onboard;
  QCOMPARE(writeSession(sessions.filePath("gs-a.ppsession"), 30, 1), QString());
  QCOMPARE(writeSession(onboard.filePath("agent-b.ppsession"), 24, 2), QString());
  MainWindow w;
  w.resize(1280, 720);
  w.show();
  LogBrowser* b = w.logBrowser();
  b->setFolders(sessions.path(), onboard.path());
  QCOMPARE(b->table()->rowCount(), 2);
  QCOMPARE(b->table()->item(0, 5)->text(), QString("agent-b.ppsession"));  // newest first
  QCOMPARE(b->table()->item(1, 2)->text(), QString("0:30"));
  QCOMPARE(b->table()->item(1, 3)->text(), QString("1"));
  QVERIFY(b->table()->item(1, 4)->text().contains("gust from the door"));
  // Two selected: the first (in the list) is replayed, the second overlaid, aligned at the
  // take-off.
  b->selectRows({1, 0});
  b->compareSelected();
  QVERIFY(w.replay());
  QCOMPARE(w.sessionPath(), onboard.filePath("agent-b.ppsession"));
  QVERIFY(w.workspace()->overlay());
  QCOMPARE(QString::fromStdString(w.workspace()->overlay()->label), QString("gs-a.ppsession"));
  QVERIFY(w.workspace()->isVisible());
  w.replay()->seek(w.replay()->endUs());
  w.onFrame();
  auto* overlay = qobject_cast<QCPGraph*>(w.workspace()->plot(0)->plottable(0));
  QVERIFY(overlay && overlay->dataCount() > 100);
  // The overlay's take-off (agent 5 + 3 s) is drawn at this run's (5 + 2.4 s).
  const double here = 5 + 0.1 * 24, there = 5 + 0.1 * 30;
  QVERIFY(std::abs(w.workspace()->overlay()->align_s - there) < 0.02);
  QVERIFY(std::abs(overlay->data()->at(0)->key -
                   (w.workspace()->overlay()->store.firstTime() + here - there)) < 0.5);
  // Open from the browser.
  b->selectRows({1});
  b->openSelected();
  QCOMPARE(w.sessionPath(), sessions.filePath("gs-a.ppsession"));
  if (const QByteArray shot = qgetenv("PINGPOSE_GS_WORKSPACE_SCREENSHOT"); !shot.isEmpty()) {
    w.openSession(sessions.filePath("gs-a.ppsession"));
    w.compareWith(onboard.filePath("agent-b.ppsession"));
    w.replay()->seek(w.replay()->startUs() + 20'000'000);
    w.onFrame();
    w.workspace()->setCursorTime(5 + 15.0);
    w.onFrame();
    w.workspace()->replotNow();
    QTest::qWait(50);
    QVERIFY(w.grab().save(QString::fromUtf8(shot)));
    w.resize(1920, 1080);
    QTest::qWait(50);
    w.onFrame();
    w.workspace()->replotNow();
    QVERIFY(w.grab().save(QString::fromUtf8(shot) + "-1080.png"));
    b->resize(980, 300);
    QVERIFY(b->grab().save(QString::fromUtf8(shot) + "-logs.png"));
  }
}

void PlotsGuiTest::replayedEventsFoldAndDoubleClickSeeks() {
  QTemporaryDir dir;
  const QString path = dir.filePath("flicker.ppsession");
  {
    session::SessionWriterConfig wc;
    wc.background_flush = false;
    wc.sync_on_close = false;
    auto writer = session::SessionWriter::create(path.toStdString(), wc);
    QVERIFY(writer.ok());
    // 4 minutes on the ground, the pattern flickering: 45 lost / found pairs.
    for (std::uint64_t k = 0; k < 240 * 10; ++k) {
      protocol::StateMessage s;
      s.time_us = 2'000'000 + k * 100'000;
      s.pose_valid = true;
      writer.value()->writeMessage(k * 100'000, s);
      if (k % 53 == 10 && k / 53 < 45) {
        writer.value()->writeMessage(
            k * 100'000 + 1,
            protocol::Event{s.time_us, protocol::Severity::kWarning, "pattern lost"});
        writer.value()->writeMessage(
            k * 100'000 + 2,
            protocol::Event{s.time_us + 300'000, protocol::Severity::kInfo, "pattern found"});
      }
    }
    writer.value()->close();
  }
  MainWindow w;
  w.show();
  QVERIFY(w.openSession(path));
  w.replay()->seek(w.replay()->endUs());
  w.onFrame();
  auto* table = w.findChild<QTableWidget*>("eventLog");
  QCOMPARE(table->rowCount(), 2);
  QVERIFY2(table->item(0, 2)->text().startsWith("pattern lost   x45"),
           qPrintable(table->item(0, 2)->text()));
  QCOMPARE(w.eventRows().rows()[1].count, 45u);
  // A double click on the row seeks to the first occurrence (agent 3.0 s, session 1.0 s).
  emit table->cellDoubleClicked(0, 0);
  QCOMPARE(w.replay()->timeUs(), 1'000'000u);
  QVERIFY(w.workspace()->cursorTime() && std::abs(*w.workspace()->cursorTime() - 3.0) < 1e-6);
  // The timeline says agent time, the plots' axis.
  QVERIFY2(w.findChild<QLabel*>("replayTimeLabel")->text().startsWith("t = 3.0 s"),
           qPrintable(w.findChild<QLabel*>("replayTimeLabel")->text()));
  QVERIFY(!w.seekToEventRow(7));
}

QTEST_MAIN(PlotsGuiTest)
#include "test_plots_gui.moc"

// The window on recorded sessions (QtTest, offscreen, no agent): replay of a synthetic
// session through the menu's code paths (openSession, the replay bar), export through the
// same runner the File menu uses, and recording notes into a file without a link.
#include <QComboBox>
#include <QDir>
#include <QLabel>
#include <QPushButton>
#include <QSignalSpy>
#include <QSlider>
#include <QStandardPaths>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QToolBar>
#include <QtTest>
#include <filesystem>

#include "autopilot_view.hpp"
#include "camera_view.hpp"
#include "commands_panel.hpp"
#include "main_window.hpp"
#include "pingpose/session/reader.hpp"
#include "pingpose/session/synthetic.hpp"
#include "plots_view.hpp"

using namespace pingpose;
using namespace pingpose::gs;
using namespace pingpose::gs::ui;

class ReplayGuiTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void replayDrivesTheViews();
  void exportMcapFromTheWindow();
  void exportCanBeCancelled();
  void recordingWithoutALinkKeepsNotes();
  void replayShowsTheAutopilotOnlyForAVehicleWithOne();

 private:
  QTemporaryDir dir_;
  QString session_path_;
  session::SyntheticSessionCounts counts_;
};

void ReplayGuiTest::initTestCase() {
  QStandardPaths::setTestModeEnabled(true);  // QSettings away from the user's
  QVERIFY(dir_.isValid());
  session_path_ = dir_.filePath("synthetic.ppsession");
  session::SessionWriterConfig wc;
  wc.background_flush = false;
  wc.sync_on_close = false;
  auto writer = session::SessionWriter::create(session_path_.toStdString(), wc);
  QVERIFY(writer.ok());
  session::SyntheticSessionConfig sc;
  sc.duration_s = 40;
  auto counts = session::writeSyntheticSession(*writer.value(), sc);
  QVERIFY(counts.ok());
  counts_ = counts.value();
  writer.value()->close();
}

void ReplayGuiTest::replayDrivesTheViews() {
  MainWindow w;
  w.show();
  QVERIFY(!w.openSession(dir_.filePath("missing.ppsession")));
  QVERIFY(w.replay() == nullptr);
  QVERIFY(w.openSession(session_path_));
  ReplaySource* replay = w.replay();
  QVERIFY(replay != nullptr);
  QVERIFY(!w.findChild<CommandsPanel*>("commandsPanel")->isEnabled());
  QVERIFY(w.findChild<QToolBar*>("replayToolBar")->isVisible());

  // The slider seeks (milliseconds since the start).
  auto* slider = w.findChild<QSlider*>("timelineSlider");
  QVERIFY(slider);
  QCOMPARE(slider->maximum(), static_cast<int>((replay->endUs() - replay->startUs()) / 1000));
  slider->setValue(25000);
  w.onFrame();
  QCOMPARE(replay->timeUs(), replay->startUs() + 25'000'000);
  const auto& reader = *replay->reader();
  std::size_t expected = 0;
  for (std::size_t i : reader.itemsOf(session::ItemKind::kState))
    expected += reader.itemTimeUs(i) <= replay->timeUs();
  QCOMPARE(w.session().store().size(), expected);
  QVERIFY(w.session().thumbnail().has_value());
  QVERIFY(w.plots()->pointCount(0, 0) > 0);
  QVERIFY(w.findChild<QLabel*>("linkStateLabel")->text().contains("REPLAY"));

  // Back to 10 s: cleared and refilled.
  slider->setValue(10000);
  w.onFrame();
  expected = 0;
  for (std::size_t i : reader.itemsOf(session::ItemKind::kState))
    expected += reader.itemTimeUs(i) <= replay->timeUs();
  QCOMPARE(w.session().store().size(), expected);

  // Event buttons move the timeline; play and speed.
  const auto next = reader.nextEvent(replay->timeUs());
  QVERIFY(next.has_value());
  QTest::mouseClick(w.findChild<QPushButton*>("nextEventButton"), Qt::LeftButton);
  QCOMPARE(replay->timeUs(), reader.itemTimeUs(*next));
  auto* speed = w.findChild<QComboBox*>("speedCombo");
  speed->setCurrentIndex(speed->findData(8.0));
  QCOMPARE(replay->speed(), 8.0);
  QTest::mouseClick(w.findChild<QPushButton*>("playButton"), Qt::LeftButton);
  QVERIFY(replay->playing());
  const std::uint64_t before = replay->timeUs();
  QTRY_VERIFY(replay->timeUs() > before + 1'000'000);  // the frame timer drives it

  const QByteArray shot = qgetenv("PINGPOSE_GS_REPLAY_SCREENSHOT");
  if (!shot.isEmpty()) {
    QTest::mouseClick(w.findChild<QPushButton*>("playButton"), Qt::LeftButton);  // pause
    slider->setValue(30000);
    w.onFrame();
    w.plots()->replotNow();
    QVERIFY(w.grab().save(QString::fromUtf8(shot), "PNG"));
  }
  // A command the agent never answered is logged with its own kind, not a default one.
  slider->setValue(slider->maximum());  // the whole session
  w.onFrame();
  QCOMPARE(w.session().store().size(), reader.countOf(session::ItemKind::kState));
  int timed_out = 0;
  for (const auto& c : w.session().commands().records()) {
    if (c.phase != CommandPhase::kTimedOut) continue;
    ++timed_out;
    const std::string text = std::string(protocol::toString(c.kind)) + ": no acknowledgement";
    bool logged = false;
    for (const auto& e : w.session().events()) logged |= e.local && e.event.text == text;
    QVERIFY2(logged, text.c_str());
  }
  QCOMPARE(timed_out, static_cast<int>(counts_.timeouts));
  w.closeReplay();
  QVERIFY(w.replay() == nullptr);
  QVERIFY(w.findChild<CommandsPanel*>("commandsPanel")->isEnabled());
}

void ReplayGuiTest::exportMcapFromTheWindow() {
  MainWindow w;
  QVERIFY(w.exportSession(ExportKind::kMcap, dir_.filePath("none.mcap")) == nullptr);
  QVERIFY(w.openSession(session_path_));
  const QString out = dir_.filePath("out.mcap");
  ExportRunner* runner = w.exportSession(ExportKind::kMcap, out);
  QVERIFY(runner != nullptr);
  QSignalSpy done(runner, &ExportRunner::finished);
  QSignalSpy progress(runner, &ExportRunner::progressChanged);
  QVERIFY(done.wait(20000));
  QVERIFY2(done.at(0).at(0).toBool(), qPrintable(done.at(0).at(1).toString()));
  // The runner is deleted later by the window; its outcome stays in lastExport().
  QVERIFY(w.lastExport().has_value());
  const auto& outcome = *w.lastExport();
  QVERIFY(outcome.ok);
  QCOMPARE(outcome.path, out);
  QCOMPARE(outcome.stats.counts.at("/pingpose/state"), counts_.states);
  QCOMPARE(outcome.stats.counts.at("/pingpose/events"), counts_.events);
  QVERIFY(progress.count() > 0);
  QVERIFY(std::filesystem::file_size(out.toStdString()) == outcome.stats.bytes);
  // MCAP magic at both ends.
  QFile f(out);
  QVERIFY(f.open(QIODevice::ReadOnly));
  const QByteArray bytes = f.readAll();
  QVERIFY(bytes.startsWith(QByteArray("\x89MCAP0\r\n", 8)));
  QVERIFY(bytes.endsWith(QByteArray("\x89MCAP0\r\n", 8)));
  QTRY_VERIFY(w.findChild<ExportRunner*>() == nullptr);  // the window let it go

  // The report and CSV through the same path.
  ExportRunner* report = w.exportSession(ExportKind::kReport, dir_.filePath("report.md"));
  QSignalSpy report_done(report, &ExportRunner::finished);
  QVERIFY(report_done.wait(20000));
  QVERIFY(report_done.at(0).at(0).toBool());
  QVERIFY(QFileInfo(dir_.filePath("report.md")).size() > 0);
  ExportRunner* csv = w.exportSession(ExportKind::kCsv, dir_.filePath("csv"));
  QSignalSpy csv_done(csv, &ExportRunner::finished);
  QVERIFY(csv_done.wait(20000));
  QVERIFY(csv_done.at(0).at(0).toBool());
  QCOMPARE(w.lastExport()->kind, ExportKind::kCsv);
  QCOMPARE(w.lastExport()->stats.counts.at("state.csv"), counts_.states);
}

void ReplayGuiTest::exportCanBeCancelled() {
  MainWindow w;
  QVERIFY(w.openSession(session_path_));
  const QString out = dir_.filePath("cancelled.mcap");
  ExportRunner* runner = w.exportSession(ExportKind::kMcap, out);
  runner->cancel();  // before or while it runs: either way no output is left
  QSignalSpy done(runner, &ExportRunner::finished);
  QVERIFY(done.wait(20000));
  if (!done.at(0).at(0).toBool()) QVERIFY(!QFileInfo::exists(out));
}

void ReplayGuiTest::recordingWithoutALinkKeepsNotes() {
  MainWindow w;
  QVERIFY(!w.addNote("not recording"));
  const QString file = dir_.filePath("notes.ppsession");
  QVERIFY(w.startRecording(file));
  QVERIFY(w.recording());
  w.onFrame();
  QTRY_VERIFY(w.findChild<QLabel*>("recLabel")->text().startsWith("REC 00:0"));
  QVERIFY(w.addNote("wind from the left"));
  QVERIFY(!w.addNote("   "));
  // Opening a session while recording stops the recording first.
  QVERIFY(w.openSession(file));
  QVERIFY(!w.recording());
  QVERIFY(!w.startRecording(dir_.filePath("other.ppsession")));  // not while replaying
  auto reader = session::SessionReader::open(file.toStdString());
  QVERIFY(reader.ok());
  QCOMPARE(reader.value()->countOf(session::ItemKind::kNote), std::size_t{1});
  QCOMPARE(reader.value()->metadata().at("role"), std::string("ground_station"));
  QVERIFY(reader.value()->metadata().count("gs_version") == 1);
}

// A session of a PX4 behind MAVLink (synthetic, with_autopilot): the autopilot dock appears
// with the status of the playback time, the status bar has its headline and the event log
// marks the vehicle's events; a session without an autopilot shows none of it.
void ReplayGuiTest::replayShowsTheAutopilotOnlyForAVehicleWithOne() {
  const QString path = dir_.filePath("autopilot.ppsession");
  {
    session::SessionWriterConfig wc;
    wc.background_flush = false;
    wc.sync_on_close = false;
    auto writer = session::SessionWriter::create(path.toStdString(), wc);
    QVERIFY(writer.ok());
    session::SyntheticSessionConfig sc;
    sc.duration_s = 40;
    sc.with_autopilot = true;
    QVERIFY(session::writeSyntheticSession(*writer.value(), sc).ok());
    writer.value()->close();
  }
  MainWindow w;
  w.resize(1600, 1000);
  w.show();
  auto* dock = w.findChild<QWidget*>("autopilotDock");
  auto* label = w.findChild<QLabel*>("autopilotLabel");
  QVERIFY(dock && label);
  QVERIFY(w.openSession(session_path_));
  w.onFrame();
  QVERIFY(!dock->isVisible());
  QVERIFY(!label->isVisible());

  QVERIFY(w.openSession(path));
  auto* slider = w.findChild<QSlider*>("timelineSlider");
  slider->setValue(20000);  // hovering
  w.onFrame();
  QVERIFY(dock->isVisible());
  QVERIFY(label->isVisible());
  QVERIFY2(label->text().startsWith("PX4 OFFBOARD ARMED"), qPrintable(label->text()));
  AutopilotView* view = w.autopilot();
  QCOMPARE(view->valueLabel("link")->text(), QString("up"));
  QCOMPARE(view->valueLabel("phase")->text(), QString("engaged"));
  QCOMPARE(view->valueLabel("landed")->text(), QString("in the air"));
  QCOMPARE(view->valueLabel("transport")->text(), QString("udp-listen:127.0.0.1:14540"));
  auto* events = w.findChild<QTableWidget*>("eventLog");
  int vehicle_rows = 0;
  for (int r = 0; r < events->rowCount(); ++r)
    if (events->item(r, 1)->text().startsWith("vehicle ") &&
        events->item(r, 2)->text().startsWith("vehicle: autopilot: mode OFFBOARD"))
      ++vehicle_rows;
  QCOMPARE(vehicle_rows, 1);

  // Back before the hand-over: disarmed, idle.
  slider->setValue(500);
  w.onFrame();
  QCOMPARE(view->valueLabel("armed")->text(), QString("disarmed"));
  QCOMPARE(view->valueLabel("phase")->text(), QString("idle"));
  QCOMPARE(view->valueLabel("landed")->text(), QString("on the ground"));
  w.closeReplay();
  w.onFrame();
  QVERIFY(!dock->isVisible());
}

QTEST_MAIN(ReplayGuiTest)
#include "test_replay_gui.moc"

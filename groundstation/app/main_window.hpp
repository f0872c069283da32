#pragma once
// The operator's window (docs/groundstation.md). A thin layer over the Qt-free core: a
// GroundSession fed by a TelemetrySource (the live LinkClient), drained by a frame timer
// at <= 30 fps that also redraws what is visible; the UI thread never waits on the network.
#include <QMainWindow>
#include <memory>
#include <optional>

#include "commands_panel.hpp"
#include "export_runner.hpp"
#include "pingpose/gs/config_sync.hpp"
#include "pingpose/gs/event_fold.hpp"
#include "pingpose/gs/link_client.hpp"
#include "pingpose/gs/log_catalog.hpp"
#include "pingpose/gs/replay_source.hpp"
#include "pingpose/gs/reprojection.hpp"
#include "pingpose/gs/session.hpp"
#include "pingpose/gs/visibility.hpp"

class QAction;
class QMenu;
class QComboBox;
class QDockWidget;
class QElapsedTimer;
class QLabel;
class QSlider;
class QToolBar;
class QLineEdit;
class QPushButton;
class QScrollArea;
class QTableWidget;
class QTabWidget;
class QTimer;

namespace pingpose::gs::ui {

class AutopilotView;
class LogBrowser;
class PlotWorkspace;
class PlotsView;
class TrajectoryView;
class CameraView;
class GainsPanel;
class ParamsPanel;
class StepOverlayView;
class StatsPanel;
class PreArmView;
class SimPanel;
class StaleOverlay;

struct MainWindowOptions {
  QString address;             // empty: the remembered one (QSettings), else 127.0.0.1:14650
  QString key_path;            // empty: the remembered one, else protocol::defaultKeyPath()
  bool connect = false;        // connect at start
  bool record = false;         // record from the start (into the session folder)
  int frame_interval_ms = 33;  // drain + redraw period (30 fps)
};

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(const MainWindowOptions& options = {}, QWidget* parent = nullptr);
  ~MainWindow() override;

  // Replaces the confirmation dialog (tests answer it offscreen).
  void setConfirmFunction(ConfirmFn confirm) { confirm_ = std::move(confirm); }
  // Starts the link; false (and the reason in the status bar) on failure.
  bool connectToAgent(const QString& address, const QString& key_path);
  void disconnectFromAgent();
  bool connected() const { return link_ && link_->running(); }
  // Sends a command if connected; returns its ticket, 0 when not connected.
  std::uint64_t sendCommand(const protocol::CommandBody& body);
  void emergencyStop();

  const GroundSession& session() const { return *session_; }
  PlotsView* plots() const { return plots_; }
  // The plot workspace (a tab beside the fixed plots).
  PlotWorkspace* workspace() const { return workspace_; }
  void showWorkspace();
  GainsPanel* gains() const { return gains_; }
  ParamsPanel* params() const { return params_; }
  StepOverlayView* stepOverlay() const { return overlay_; }
  StatsPanel* stats() const { return stats_; }
  CameraView* camera() const { return camera_; }
  TrajectoryView* trajectory() const { return trajectory_; }
  CommandsPanel* commands() const { return commands_; }
  AutopilotView* autopilot() const { return autopilot_; }
  PreArmView* prearm() const { return prearm_; }
  // A panel (dock) of another view: tabbed with Statistics and Gains under the views, and
  // listed in the View menu; it can be moved, split off or closed.
  void addPanel(QDockWidget* dock);
  // The error that stopped the last connection attempt (bad address, unreadable key file),
  // shown above the views until a connection starts; empty when none.
  const QString& connectionError() const { return connection_error_; }
  std::uint64_t frames() const { return frames_; }
  // The visibility envelope from the agent's configuration (nullopt before get_config).
  const std::optional<EnvelopeModel>& envelope() const { return envelope_model_; }

  // --- Recording (docs/groundstation.md, "Recording") ---
  // Starts recording into path (empty: a new gs-UTC.ppsession in the remembered session
  // folder, default ~/pingpose-sessions); false (reason in the status bar) on failure.
  bool startRecording(const QString& path = {});
  void stopRecording();
  bool recording() const { return recorder_ != nullptr; }
  // The file being recorded, else the last one recorded or opened (empty if none).
  const QString& sessionPath() const { return session_path_; }
  // A free-text note into the recording; false when not recording or the text is empty.
  bool addNote(const QString& text);

  // --- Replay ---
  // Disconnects (and stops recording), opens the session file and shows it from its start,
  // paused; false (reason in the status bar) if it cannot be read.
  bool openSession(const QString& path);
  void closeReplay();
  ReplaySource* replay() const { return replay_.get(); }
  // Replay: seeks to the first occurrence of the event log's row (what a double click does)
  // and puts the workspace's cursor on it; false when not replaying or the row has no event.
  bool seekToEventRow(int row);
  // The event log's rows (repeats folded, with counts).
  const EventFolder& eventRows() const { return event_folder_; }

  // --- Logs (docs/groundstation.md, "Logs") ---
  // The log browser (File > Browse logs...), made on first use.
  LogBrowser* logBrowser();
  // Overlays the run in path on the one shown (workspace); false with the reason in the
  // status bar when it cannot be read.
  bool compareWith(const QString& path);

  // --- Export of the open replay, else of the last recorded session ---
  // Starts the export on a worker thread behind a (non-blocking) progress dialog and
  // returns its runner (owned by the window until it finishes), or nullptr when there is no
  // session to export. The menu items ask for the path (and whether to write over an
  // existing one) and call this; without overwrite an existing output is refused.
  ExportRunner* exportSession(ExportKind kind, const QString& path, bool overwrite = false);
  // The outcome of the last export that finished (the runner itself is deleted later).
  struct ExportOutcome {
    ExportKind kind = ExportKind::kMcap;
    QString path;
    bool ok = false;
    QString message;
    session::ExportStats stats;
  };
  const std::optional<ExportOutcome>& lastExport() const { return last_export_; }

 public slots:
  // One frame: drain the source into the session, redraw what changed.
  void onFrame();
  // Shrinks the window to the screen's available height when it has grown past it.
  void fitToScreen();

 protected:
  // Asks before closing while the vehicle is armed or in the air (vehicleActive).
  void closeEvent(QCloseEvent* event) override;
  void changeEvent(QEvent* event) override;

 private:
  void showHelp(bool about);
  void setConnectionError(const QString& text);
  void buildUi();
  void buildMenus();
  void buildReplayBar();
  void resetView();
  void updateReplayBar();
  void exportFromMenu(ExportKind kind);
  QString sessionFolder() const;
  void updateStatusBar();
  void updateEvents();
  void updateAutopilot();
  void applyConfig();
  void checkTarget();

  MainWindowOptions options_;
  std::unique_ptr<GroundSession> session_;
  std::unique_ptr<LinkClient> link_;
  RigModel rig_;
  ConfirmFn confirm_;
  QTimer* frame_timer_ = nullptr;
  std::vector<TelemetryItem> items_;
  std::uint64_t frames_ = 0;
  std::uint64_t thumbnail_drawn_ = 0, config_seen_ = 0, events_seen_ = 0;
  // get_config again on reconnection, agent restart and configuration change.
  ConfigSync config_sync_;
  QString config_reason_;  // why the latest fetch was made, for the gains panel
  std::optional<EnvelopeModel> envelope_model_;
  std::optional<VisibilityEnvelope> envelope_;
  // The last target check: (target, set-point) it was made for.
  std::optional<std::pair<std::optional<SetpointPose>, std::optional<SetpointPose>>> checked_;
  QString shown_verdict_;  // the target verdict last shown, to scroll only when it changes

  std::shared_ptr<session::SessionWriter> recorder_;
  QString session_path_;
  bool config_recorded_ = false;
  std::unique_ptr<ReplaySource> replay_;
  std::unique_ptr<QElapsedTimer> replay_clock_;
  bool force_redraw_ = false;
  std::optional<ExportOutcome> last_export_;

  QAction* record_action_ = nullptr;
  QLineEdit* note_edit_ = nullptr;
  QLabel* rec_label_ = nullptr;
  QToolBar* replay_bar_ = nullptr;
  QPushButton* play_button_ = nullptr;
  QSlider* timeline_ = nullptr;
  QComboBox* speed_combo_ = nullptr;
  QLabel* replay_time_label_ = nullptr;
  QLineEdit* address_edit_ = nullptr;
  QLineEdit* key_edit_ = nullptr;
  QPushButton* connect_button_ = nullptr;
  QPushButton* estop_button_ = nullptr;
  PlotsView* plots_ = nullptr;
  TrajectoryView* trajectory_ = nullptr;
  CameraView* camera_ = nullptr;
  CommandsPanel* commands_ = nullptr;
  QScrollArea* commands_scroll_ = nullptr;
  GainsPanel* gains_ = nullptr;
  ParamsPanel* params_ = nullptr;
  StepOverlayView* overlay_ = nullptr;
  std::uint64_t schema_seen_ = 0;
  std::uint64_t gain_marks_time_ = ~std::uint64_t{0};  // the newest gain change marked
  StatsPanel* stats_ = nullptr;
  QTableWidget* events_ = nullptr;
  EventFolder event_folder_;
  QTabWidget* views_ = nullptr;  // the fixed plots | the workspace
  PlotWorkspace* workspace_ = nullptr;
  LogBrowser* log_browser_ = nullptr;
  std::unique_ptr<AgentTimeline> agent_timeline_;  // of the replayed session
  // The vehicle's autopilot: shown from the first status of a session on (a vehicle with
  // one), with its headline in the status bar.
  AutopilotView* autopilot_ = nullptr;
  QDockWidget* autopilot_dock_ = nullptr;
  QLabel* autopilot_label_ = nullptr;
  QLabel* link_label_ = nullptr;
  QLabel* rate_label_ = nullptr;
  QLabel* loss_label_ = nullptr;
  QLabel* rtt_label_ = nullptr;
  QLabel* heartbeat_label_ = nullptr;
  QLabel* flight_label_ = nullptr;
  QLabel* state_reason_label_ = nullptr;
  PreArmView* prearm_ = nullptr;
  SimPanel* sim_panel_ = nullptr;
  std::vector<StaleOverlay*> stale_overlays_;
  QDockWidget* panel_anchor_ = nullptr;  // the tab group addPanel adds to
  QMenu* view_menu_ = nullptr;
  QString connection_error_;
  QLabel* drops_label_ = nullptr;
  // Why the link is not up (GroundLink::diagnose()), above the views while it is not.
  QLabel* diagnosis_label_ = nullptr;
};

}  // namespace pingpose::gs::ui

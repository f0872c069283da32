#pragma once
// The operator's window (docs/groundstation.md). A thin layer over the Qt-free core: a
// GroundSession fed by a TelemetrySource (the live LinkClient), drained by a frame timer
// at <= 30 fps that also redraws what is visible; the UI thread never waits on the network.
#include <QMainWindow>
#include <memory>

#include "commands_panel.hpp"
#include "pingpose/gs/link_client.hpp"
#include "pingpose/gs/reprojection.hpp"
#include "pingpose/gs/session.hpp"

class QLabel;
class QLineEdit;
class QPushButton;
class QTableWidget;
class QTimer;

namespace pingpose::gs::ui {

class PlotsView;
class TrajectoryView;
class CameraView;
class GainsPanel;
class StatsPanel;

struct MainWindowOptions {
  QString address;             // empty: the remembered one (QSettings), else 127.0.0.1:14650
  QString key_path;            // empty: the remembered one, else protocol::defaultKeyPath()
  bool connect = false;        // connect at start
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
  GainsPanel* gains() const { return gains_; }
  StatsPanel* stats() const { return stats_; }
  CameraView* camera() const { return camera_; }
  TrajectoryView* trajectory() const { return trajectory_; }
  std::uint64_t frames() const { return frames_; }

 public slots:
  // One frame: drain the source into the session, redraw what changed.
  void onFrame();

 private:
  void buildUi();
  void updateStatusBar();
  void updateEvents();

  MainWindowOptions options_;
  std::unique_ptr<GroundSession> session_;
  std::unique_ptr<LinkClient> link_;
  RigModel rig_;
  ConfirmFn confirm_;
  QTimer* frame_timer_ = nullptr;
  std::vector<TelemetryItem> items_;
  std::uint64_t frames_ = 0;
  std::uint64_t thumbnail_drawn_ = 0, config_seen_ = 0, events_seen_ = 0;
  bool config_requested_ = false;

  QLineEdit* address_edit_ = nullptr;
  QLineEdit* key_edit_ = nullptr;
  QPushButton* connect_button_ = nullptr;
  QPushButton* estop_button_ = nullptr;
  PlotsView* plots_ = nullptr;
  TrajectoryView* trajectory_ = nullptr;
  CameraView* camera_ = nullptr;
  CommandsPanel* commands_ = nullptr;
  GainsPanel* gains_ = nullptr;
  StatsPanel* stats_ = nullptr;
  QTableWidget* events_ = nullptr;
  QLabel* link_label_ = nullptr;
  QLabel* rate_label_ = nullptr;
  QLabel* loss_label_ = nullptr;
  QLabel* rtt_label_ = nullptr;
  QLabel* heartbeat_label_ = nullptr;
  QLabel* flight_label_ = nullptr;
};

}  // namespace pingpose::gs::ui

#include "main_window.hpp"

#include <algorithm>

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressDialog>
#include <QPushButton>
#include <QScreen>
#include <QScrollArea>
#include <QSettings>
#include <QSlider>
#include <QSplitter>
#include <QStatusBar>
#include <QStyle>
#include <QTabWidget>
#include <QTableWidget>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>

#include "autopilot_view.hpp"
#include "camera_view.hpp"
#include "gains_panel.hpp"
#include "help.hpp"
#include "log_browser.hpp"
#include "params_panel.hpp"
#include "pingpose/common/transforms.hpp"
#include "pingpose/gs/address.hpp"
#include "pingpose/gs/gains.hpp"
#include "pingpose/gs/link_health.hpp"
#include "pingpose/gs/operator_state.hpp"
#include "pingpose/gs/plot_layout.hpp"
#include "pingpose/gs/recording.hpp"
#include "pingpose/protocol/auth.hpp"
#include "pingpose/session/format.hpp"
#include "plot_workspace.hpp"
#include "plots_view.hpp"
#include "prearm_view.hpp"
#include "sim_panel.hpp"
#include "stale_overlay.hpp"
#include "stats_panel.hpp"
#include "step_overlay_view.hpp"
#include "trajectory_view.hpp"

namespace pingpose::gs::ui {

namespace {

// Restyles only on a change: setStyleSheet repolishes the widget even for the same sheet.
void setStyleIfChanged(QWidget* w, const QString& sheet) {
  if (w->styleSheet() != sheet) w->setStyleSheet(sheet);
}

QString flightStateText(std::optional<protocol::FlightState> s, bool stale) {
  if (!s) return QObject::tr("NO STATE");
  const QString name = QString::fromUtf8(protocol::toString(*s)).toUpper().replace('_', ' ');
  // The last state received, not the vehicle's now.
  if (stale)
    return QString("%1 <span style=\"font-size: 11pt; font-weight: normal;\">%2</span>")
        .arg(name, QObject::tr("(stale: LINK LOST)"));
  // Latched: nothing but a reset leaves the state, so say so where the operator looks.
  if (isLatched(*s))
    return QString("%1 <span style=\"font-size: 11pt; font-weight: normal;\">%2</span>")
        .arg(name, QObject::tr("latched: send Reset"));
  return name;
}

QString flightStateStyle(std::optional<protocol::FlightState> s, bool stale) {
  QString bg = "#888888";
  if (s && !stale) {
    switch (*s) {
      case protocol::FlightState::kIdle:
        bg = "#6c757d";
        break;
      case protocol::FlightState::kArmed:
        bg = "#d9822b";
        break;
      case protocol::FlightState::kTakingOff:
      case protocol::FlightState::kLanding:
        bg = "#1f6fd1";
        break;
      case protocol::FlightState::kHovering:
        bg = "#1e9e48";
        break;
      case protocol::FlightState::kLanded:
        bg = "#495057";
        break;
      case protocol::FlightState::kFailsafe:
        bg = "#c81e1e";
        break;
      case protocol::FlightState::kEmergencyStopped:
      case protocol::FlightState::kCrashed:
        bg = "#7a0f0f";  // latched: darker than a failsafe, until reset
        break;
    }
  }
  return QString(
             "QLabel { background: %1; color: %2; font-size: 18pt; font-weight: bold; "
             "padding: 1px 12px; border-radius: 4px; }")
      .arg(bg, stale ? "#dddddd" : "white");
}

// A panel in a scroll area, so that its height does not set the window's minimum (the
// window fits 1280 x 720).
QScrollArea* scrollable(QWidget* panel, bool horizontal = true) {
  auto* area = new QScrollArea;
  if (!horizontal) area->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  area->setWidget(panel);
  area->setWidgetResizable(true);
  area->setFrameShape(QFrame::NoFrame);
  return area;
}

// Info in the palette's text colour (readable on a dark or light palette); the others in
// colours that read on both.
QColor severityColour(protocol::Severity s, const QPalette& palette) {
  switch (s) {
    case protocol::Severity::kDebug:
      return QColor(130, 130, 130);
    case protocol::Severity::kInfo:
      return palette.color(QPalette::Text);
    case protocol::Severity::kWarning:
      return QColor(215, 125, 0);
    case protocol::Severity::kError:
    case protocol::Severity::kCritical:
      return QColor(200, 20, 20);
  }
  return palette.color(QPalette::Text);
}

}  // namespace

MainWindow::MainWindow(const MainWindowOptions& options, QWidget* parent)
    : QMainWindow(parent), options_(options), session_(std::make_unique<GroundSession>()) {
  confirm_ = [this](const QString& title, const QString& text) {
    return QMessageBox::question(this, title, text, QMessageBox::Yes | QMessageBox::Cancel,
                                 QMessageBox::Cancel) == QMessageBox::Yes;
  };
  buildUi();
  QSettings settings;
  QString address = options.address;
  if (address.isEmpty())
    address = settings.value("agent/address", QString("127.0.0.1:%1").arg(protocol::kDefaultPort))
                  .toString();
  QString key = options.key_path;
  if (key.isEmpty())
    key =
        settings.value("agent/key", QString::fromStdString(protocol::defaultKeyPath())).toString();
  address_edit_->setText(address);
  key_edit_->setText(key);

  frame_timer_ = new QTimer(this);
  frame_timer_->setInterval(options.frame_interval_ms);
  connect(frame_timer_, &QTimer::timeout, this, &MainWindow::onFrame);
  frame_timer_->start();
  if (options.record) startRecording();  // first, so the recording has the whole connection
  if (options.connect) connectToAgent(address, key);
  updateStatusBar();
}

MainWindow::~MainWindow() {
  if (link_) link_->stop();
  stopRecording();
}

void MainWindow::buildUi() {
  setWindowTitle("pingpose-gs");
  resize(1600, 1000);

  // --- Connection and emergency stop ---
  // One row that fits 1280 px: connection, recording, E-STOP (nothing in an overflow menu).
  auto* bar = addToolBar(tr("Connection"));
  bar->setObjectName("connectionToolBar");
  bar->setMovable(false);
  bar->addWidget(new QLabel(tr(" Agent ")));
  address_edit_ = new QLineEdit;
  address_edit_->setObjectName("agentAddress");
  address_edit_->setPlaceholderText("HOST:PORT");
  address_edit_->setFixedWidth(150);
  bar->addWidget(address_edit_);
  bar->addWidget(new QLabel(tr("  Key ")));
  key_edit_ = new QLineEdit;
  key_edit_->setObjectName("keyPath");
  key_edit_->setFixedWidth(190);
  bar->addWidget(key_edit_);
  auto* browse = new QPushButton(tr("..."));
  browse->setFixedWidth(30);
  bar->addWidget(browse);
  connect_button_ = new QPushButton(tr("Connect"));
  connect_button_->setObjectName("connectButton");
  connect_button_->setMinimumWidth(90);
  bar->addWidget(connect_button_);
  bar->addSeparator();
  record_action_ = new QAction(tr("&Record"), this);
  record_action_->setObjectName("recordAction");
  record_action_->setCheckable(true);
  record_action_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));
  record_action_->setToolTip(
      tr("Record everything the link receives and sends to a session file (Ctrl+R)"));
  connect(record_action_, &QAction::triggered, this, [this](bool on) {
    if (on)
      startRecording();
    else
      stopRecording();
  });
  bar->addAction(record_action_);
  bar->widgetForAction(record_action_)->setObjectName("recordButton");
  note_edit_ = new QLineEdit;
  note_edit_->setObjectName("noteEdit");
  note_edit_->setPlaceholderText(tr("note for the recording (Enter)"));
  note_edit_->setMinimumWidth(120);
  note_edit_->setMaximumWidth(260);
  note_edit_->setEnabled(false);
  bar->addWidget(note_edit_);
  connect(note_edit_, &QLineEdit::returnPressed, this, [this] {
    if (addNote(note_edit_->text())) note_edit_->clear();
  });
  auto* spacer = new QWidget;
  spacer->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Preferred);
  bar->addWidget(spacer);
  estop_button_ = new QPushButton(tr("E-STOP  (F12)"));
  estop_button_->setObjectName("estopButton");
  estop_button_->setToolTip(tr("Motors off now, in any state. Shortcut: F12 or Ctrl+Space"));
  estop_button_->setStyleSheet(
      "QPushButton { background: #d00000; color: white; font-size: 14pt; font-weight: bold; "
      "padding: 6px 22px; border: 2px solid #700000; border-radius: 5px; }"
      "QPushButton:pressed { background: #900000; }");
  bar->addWidget(estop_button_);
  auto* estop_action = new QAction(tr("Emergency stop"), this);
  estop_action->setObjectName("estopAction");
  estop_action->setShortcuts({QKeySequence(Qt::Key_F12), QKeySequence(Qt::CTRL | Qt::Key_Space)});
  estop_action->setShortcutContext(Qt::ApplicationShortcut);
  addAction(estop_action);
  connect(estop_action, &QAction::triggered, this, &MainWindow::emergencyStop);
  connect(estop_button_, &QPushButton::clicked, this, &MainWindow::emergencyStop);
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, tr("Link key file"), key_edit_->text());
    if (!f.isEmpty()) key_edit_->setText(f);
  });
  connect(connect_button_, &QPushButton::clicked, this, [this] {
    if (connected())
      disconnectFromAgent();
    else
      connectToAgent(address_edit_->text(), key_edit_->text());
  });

  // --- The state strip: what the operator must not miss, under the toolbar at full width ---
  addToolBarBreak();
  auto* state_bar = addToolBar(tr("State"));
  state_bar->setObjectName("stateToolBar");
  state_bar->setMovable(false);
  flight_label_ = new QLabel;
  flight_label_->setObjectName("flightStateLabel");
  flight_label_->setMinimumWidth(220);
  flight_label_->setAlignment(Qt::AlignCenter);
  state_bar->addWidget(flight_label_);
  state_reason_label_ = new QLabel;
  state_reason_label_->setObjectName("stateReasonLabel");
  state_reason_label_->setTextFormat(Qt::PlainText);
  state_reason_label_->setMaximumWidth(360);
  state_reason_label_->hide();
  state_bar->addWidget(state_reason_label_);
  state_bar->addSeparator();
  prearm_ = new PreArmView;
  prearm_->setObjectName("prearmView");
  state_bar->addWidget(prearm_);

  // --- Centre: plots | camera + trajectory ---
  auto* splitter = new QSplitter(Qt::Horizontal);
  plots_ = new PlotsView;
  plots_->setObjectName("plotsView");
  views_ = new QTabWidget;
  views_->setObjectName("viewTabs");
  views_->addTab(plots_, tr("Plots"));
  workspace_ = new PlotWorkspace;
  workspace_->setObjectName("plotWorkspace");
  views_->addTab(workspace_, tr("Workspace"));
  splitter->addWidget(views_);
  // The workspace's layout of the last run is restored (QSettings, workspace/layout).
  if (auto l = parsePlotLayout(QSettings().value("workspace/layout").toString().toStdString(),
                               "settings workspace/layout");
      l && QSettings().contains("workspace/layout"))
    workspace_->setPlotLayout(l.value());
  connect(workspace_, &PlotWorkspace::layoutChanged, this, [this] {
    QSettings().setValue("workspace/layout",
                         QString::fromStdString(serializePlotLayout(workspace_->plotLayout())));
  });
  connect(views_, &QTabWidget::currentChanged, this, [this](int) { force_redraw_ = true; });
  auto* right = new QSplitter(Qt::Vertical);
  camera_ = new CameraView;
  camera_->setObjectName("cameraView");
  right->addWidget(camera_);
  trajectory_ = new TrajectoryView;
  trajectory_->setObjectName("trajectoryView");
  right->addWidget(trajectory_);
  right->setStretchFactor(0, 1);
  right->setStretchFactor(1, 1);
  splitter->addWidget(right);
  splitter->setStretchFactor(0, 3);
  splitter->setStretchFactor(1, 2);
  auto* central = new QWidget;
  auto* central_layout = new QVBoxLayout(central);
  central_layout->setContentsMargins(0, 0, 0, 0);
  central_layout->setSpacing(2);
  diagnosis_label_ = new QLabel;
  diagnosis_label_->setObjectName("linkDiagnosisLabel");
  diagnosis_label_->setWordWrap(true);
  diagnosis_label_->hide();
  central_layout->addWidget(diagnosis_label_);
  central_layout->addWidget(splitter, 1);
  setCentralWidget(central);
  // During LINK LOST the views keep the last data, veiled.
  const QString stale = tr("LINK LOST: stale data");
  for (QWidget* v : {static_cast<QWidget*>(plots_), static_cast<QWidget*>(camera_),
                     static_cast<QWidget*>(trajectory_)})
    stale_overlays_.push_back(new StaleOverlay(v, stale));

  // --- Docks ---
  SendFn send = [this](const protocol::CommandBody& b) { return sendCommand(b); };
  commands_ = new CommandsPanel(send, &confirm_);
  commands_->setObjectName("commandsPanel");
  auto* commands_dock = new QDockWidget(tr("Commands"), this);
  commands_dock->setObjectName("commandsDock");
  commands_scroll_ = scrollable(commands_, false);
  commands_scroll_->setMinimumWidth(commands_->minimumSizeHint().width() +
                                    style()->pixelMetric(QStyle::PM_ScrollBarExtent) + 2);
  commands_dock->setWidget(commands_scroll_);
  commands_dock->setFeatures(QDockWidget::DockWidgetMovable);
  addDockWidget(Qt::LeftDockWidgetArea, commands_dock);
  // The commands take the whole height on the left; the other docks go under the views.
  setCorner(Qt::BottomLeftCorner, Qt::LeftDockWidgetArea);
  // Above the commands, once the vehicle turns out to have an autopilot.
  autopilot_ = new AutopilotView;
  autopilot_->setObjectName("autopilotView");
  autopilot_dock_ = new QDockWidget(tr("Autopilot"), this);
  autopilot_dock_->setObjectName("autopilotDock");
  autopilot_dock_->setWidget(autopilot_);
  autopilot_dock_->setFeatures(QDockWidget::DockWidgetMovable);
  addDockWidget(Qt::LeftDockWidgetArea, autopilot_dock_);
  splitDockWidget(autopilot_dock_, commands_dock, Qt::Vertical);
  autopilot_dock_->hide();

  events_ = new QTableWidget(0, 3);
  events_->setObjectName("eventLog");
  events_->setHorizontalHeaderLabels({tr("agent time [s]"), tr("severity"), tr("event")});
  events_->horizontalHeader()->setStretchLastSection(true);
  events_->verticalHeader()->setVisible(false);
  events_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  events_->setColumnWidth(0, 105);
  events_->setColumnWidth(1, 95);
  events_->verticalHeader()->setDefaultSectionSize(22);
  events_->setWordWrap(false);
  events_->setTextElideMode(Qt::ElideRight);
  events_->setToolTip(
      tr("Repeats fold into one row with a count; in replay a double click "
         "seeks to the event"));
  connect(events_, &QTableWidget::cellDoubleClicked, this,
          [this](int row, int) { seekToEventRow(row); });
  // The panels under the views: Events beside a tab group (Statistics, Gains and the
  // panels added with addPanel), so one more panel costs a tab, not screen height.
  auto* events_dock = new QDockWidget(tr("Events"), this);
  events_dock->setObjectName("eventsDock");
  events_dock->setWidget(events_);
  events_dock->setFeatures(QDockWidget::DockWidgetMovable);
  events_dock->setMinimumHeight(80);
  addDockWidget(Qt::BottomDockWidgetArea, events_dock);

  stats_ = new StatsPanel;
  stats_->setObjectName("statsPanel");
  auto* stats_dock = new QDockWidget(tr("Statistics"), this);
  stats_dock->setObjectName("statsDock");
  stats_dock->setWidget(scrollable(stats_));
  stats_dock->setFeatures(QDockWidget::DockWidgetMovable);
  addDockWidget(Qt::BottomDockWidgetArea, stats_dock);
  splitDockWidget(events_dock, stats_dock, Qt::Horizontal);
  panel_anchor_ = stats_dock;

  gains_ = new GainsPanel(send, &confirm_);
  gains_->setObjectName("gainsPanel");
  auto* gains_dock = new QDockWidget(tr("Gains"), this);
  gains_dock->setObjectName("gainsDock");
  gains_dock->setWidget(scrollable(gains_));
  // Statistics and Gains side by side: a step's readout while its gains are tuned. The
  // other panels are tabs beside Statistics (addPanel).
  gains_dock->setFeatures(QDockWidget::DockWidgetMovable);
  addDockWidget(Qt::BottomDockWidgetArea, gains_dock);
  splitDockWidget(stats_dock, gains_dock, Qt::Horizontal);
  sim_panel_ = new SimPanel(send);
  sim_panel_->setObjectName("simPanel");
  auto* sim_dock = new QDockWidget(tr("Simulator"), this);
  sim_dock->setObjectName("simDock");
  sim_dock->setWidget(scrollable(sim_panel_));
  addPanel(sim_dock);
  params_ = new ParamsPanel(send, &confirm_);
  params_->setObjectName("paramsPanel");
  auto* params_dock = new QDockWidget(tr("Parameters"), this);
  params_dock->setObjectName("paramsDock");
  params_dock->setWidget(scrollable(params_));
  addPanel(params_dock);
  overlay_ = new StepOverlayView;
  overlay_->setObjectName("stepOverlay");
  auto* overlay_dock = new QDockWidget(tr("Step overlay"), this);
  overlay_dock->setObjectName("stepOverlayDock");
  overlay_dock->setWidget(scrollable(overlay_));
  addPanel(overlay_dock);
  stats_dock->raise();
  connect(params_, &ParamsPanel::fetchRequested, this, [this] {
    config_reason_ = tr("read from the agent");
    sendCommand(protocol::GetConfigCmd{});
  });
  // Heights and widths for 1280 x 720 (the smallest supported); larger windows give the
  // extra to the views.
  resizeDocks({events_dock}, {210}, Qt::Vertical);
  resizeDocks({events_dock, stats_dock, gains_dock}, {330, 400, 550}, Qt::Horizontal);
  resizeDocks({commands_dock}, {330}, Qt::Horizontal);
  connect(gains_, &GainsPanel::fetchRequested, this, [this] {
    config_reason_ = tr("read from the agent");
    sendCommand(protocol::GetConfigCmd{});
  });

  // --- Status bar ---
  auto* sb = statusBar();
  auto add = [sb](const char* name, int min_width) {
    auto* l = new QLabel;
    l->setObjectName(name);
    l->setMinimumWidth(min_width);
    l->setStyleSheet("QLabel { font-size: 11pt; padding: 0 6px; }");
    sb->addPermanentWidget(l);
    return l;
  };
  link_label_ = add("linkStateLabel", 130);
  autopilot_label_ = add("autopilotLabel", 0);
  autopilot_label_->hide();
  drops_label_ = add("agentDropsLabel", 0);
  drops_label_->hide();
  rate_label_ = add("rateLabel", 70);
  loss_label_ = add("lossLabel", 70);
  rtt_label_ = add("rttLabel", 90);
  heartbeat_label_ = add("heartbeatLabel", 130);
  rec_label_ = new QLabel;
  rec_label_->setObjectName("recLabel");
  rec_label_->setStyleSheet(
      "QLabel { font-size: 11pt; font-weight: bold; color: white; background: #c81e1e; "
      "padding: 2px 8px; border-radius: 3px; }");
  rec_label_->hide();
  sb->insertPermanentWidget(0, rec_label_);

  buildMenus();
  buildReplayBar();
}

bool MainWindow::connectToAgent(const QString& address, const QString& key_path) {
  if (link_) disconnectFromAgent();
  if (replay_) closeReplay();
  const auto hp = parseHostPort(address.toStdString(), protocol::kDefaultPort);
  if (!hp) {
    setConnectionError(tr("agent address '%1' is not HOST:PORT").arg(address));
    link_label_->setText(tr("bad address"));
    return false;
  }
  LinkClientConfig c;
  c.agent_host = hp->host;
  c.agent_port = hp->port;
  c.key_path = key_path.toStdString();
  auto link = std::make_unique<LinkClient>(c);
  link->setRecorder(recorder_);  // before start(): a recording misses no datagram
  if (auto e = link->start()) {
    setConnectionError(QString::fromStdString(*e));
    link_label_->setText(tr("not connected"));
    link_label_->setToolTip(QString::fromStdString(*e));
    return false;
  }
  link_ = std::move(link);
  setConnectionError({});  // fixed: the link runs (why it may not come up is diagnosed)
  config_sync_.reset();
  QSettings settings;
  settings.setValue("agent/address", QString::fromStdString(formatHostPort(*hp)));
  settings.setValue("agent/key", key_path);
  address_edit_->setText(QString::fromStdString(formatHostPort(*hp)));
  connect_button_->setText(tr("Disconnect"));
  address_edit_->setEnabled(false);
  key_edit_->setEnabled(false);
  setWindowTitle(QString("pingpose-gs  %1").arg(address_edit_->text()));
  return true;
}

void MainWindow::setConnectionError(const QString& text) {
  connection_error_ = text;
  updateStatusBar();
}

void MainWindow::closeEvent(QCloseEvent* event) {
  // Leaving a vehicle with running motors to the link-loss failsafe is a decision, not a
  // stray Ctrl+Q.
  const auto state = session_->flightState();
  if (connected() && !replay_ && vehicleActive(state)) {
    const QString name = QString::fromUtf8(protocol::toString(*state)).toUpper().replace('_', ' ');
    if (!confirm_(tr("Quit"),
                  tr("The vehicle is %1. Quit the ground station anyway?\n\nThe agent will see "
                     "the link go silent and run its link-loss failsafe (hold, then land).")
                      .arg(name))) {
      event->ignore();
      return;
    }
  }
  QMainWindow::closeEvent(event);
}

void MainWindow::changeEvent(QEvent* event) {
  QMainWindow::changeEvent(event);
  // A new palette (the system switched between dark and light): recolour what carries
  // colours of its own.
  if ((event->type() == QEvent::PaletteChange ||
       event->type() == QEvent::ApplicationPaletteChange) &&
      events_) {
    events_->setRowCount(0);
    events_seen_ = 0;
    event_folder_.clear();
    updateEvents();
  }
}

void MainWindow::fitToScreen() {
  const QScreen* s = screen();
  if (!s) return;
  const QRect avail = s->availableGeometry();
  const int frame_extra = frameGeometry().height() - height();
  const int max_height = avail.height() - frame_extra;
  if (height() > max_height) resize(width(), std::max(minimumSizeHint().height(), max_height));
}

void MainWindow::disconnectFromAgent() {
  if (!link_) return;
  link_->stop();
  link_->drain(items_);
  session_->ingest(items_);
  items_.clear();
  link_.reset();
  connect_button_->setText(tr("Connect"));
  address_edit_->setEnabled(true);
  key_edit_->setEnabled(true);
  updateStatusBar();
}

std::uint64_t MainWindow::sendCommand(const protocol::CommandBody& body) {
  if (!connected()) return 0;
  return link_->sendCommand(body);
}

void MainWindow::emergencyStop() {
  if (sendCommand(protocol::EmergencyStopCmd{}) == 0) {
    statusBar()->showMessage(tr("EMERGENCY STOP NOT SENT: not connected"), 10000);
    return;
  }
  statusBar()->showMessage(tr("emergency stop sent"), 5000);
}

void MainWindow::onFrame() {
  ++frames_;
  if (link_) {
    items_.clear();
    link_->drain(items_);
    session_->ingest(items_);
  }
  if (replay_) {
    replay_->advance(static_cast<double>(replay_clock_->restart()) * 1e-3);
    if (replay_->takeReset()) resetView();
    items_.clear();
    replay_->drain(items_);
    session_->ingest(items_);
    updateReplayBar();
  }
  // The rig, the gains and the visibility envelope come from the agent's configuration,
  // asked for at every (re)connection, agent restart and configuration change.
  if (link_) {
    if (auto reason = config_sync_.due(session_->link(), session_->commands())) {
      config_reason_ = QString::fromStdString(*reason);
      config_sync_.sent(sendCommand(protocol::GetConfigCmd{}));
    }
    if (auto page =
            config_sync_.schemaDue(session_->link(), session_->commands(), session_->schemaPages()))
      config_sync_.schemaSent(sendCommand(protocol::GetSchemaCmd{*page}));
  }
  if (session_->schemaVersion() != schema_seen_ && session_->schemaPages().complete()) {
    schema_seen_ = session_->schemaVersion();
    params_->setSchema(session_->schemaPages().specs());
    if (session_->config()) params_->setAgentConfig(session_->config()->yaml);
  }
  if (session_->configVersion() != config_seen_ && session_->config()) {
    config_seen_ = session_->configVersion();
    applyConfig();
  }
  checkTarget();
  // The agent's configuration goes into the recording's metadata too (the raw config
  // datagrams are recorded anyway; metadata is what a reader looks at first).
  if (recorder_ && !config_recorded_ && session_->config()) {
    config_recorded_ = true;
    recorder_->writeMetadata(recorder_->nowUs(), {{"config", session_->config()->yaml}});
  }
  if (session_->thumbnailVersion() != thumbnail_drawn_ && session_->thumbnail()) {
    thumbnail_drawn_ = session_->thumbnailVersion();
    const auto& th = *session_->thumbnail();
    camera_->setThumbnail(th, session_->stateNear(th.time_us), rig_);
  }
  const TelemetryStore& store = session_->store();
  const bool force = std::exchange(force_redraw_, false);
  plots_->refresh(store, force);
  if (views_->currentWidget() == workspace_) workspace_->refresh(*session_, force);
  if (force || frames_ % 2 == 0) trajectory_->refresh(store, force);
  if (force || frames_ % 15 == 0) {
    stats_->refresh(store);
    overlay_->refresh(*session_);
  }
  commands_->refresh(*session_);
  gains_->refresh(*session_);
  sim_panel_->refresh(*session_, link_ != nullptr && !replay_);
  updateEvents();
  // Gain changes (from any station) as marks on the plots' time axis.
  const auto& changes = session_->gainChanges();
  const std::uint64_t newest = changes.empty() ? 0 : changes.back().time_us + changes.size();
  if (newest != gain_marks_time_) {
    gain_marks_time_ = newest;
    std::vector<std::pair<double, QString>> marks;
    for (const auto& e : changes) {
      // "gains roll set by 127.0.0.1:5000: kp 1 ki ..." -> "roll gains"
      const QString text = QString::fromStdString(e.text);
      marks.emplace_back(static_cast<double>(e.time_us) * 1e-6,
                         text.section(' ', 1, 1) + tr(" gains"));
    }
    plots_->setMarkers(marks);
  }
  updateAutopilot();
  if (frames_ % 3 == 0) updateStatusBar();
}

void MainWindow::updateAutopilot() {
  autopilot_->refresh(*session_);
  // Shown from a session's first status on: a restarted agent without an autopilot leaves
  // the panel saying so rather than vanishing under the operator's eyes.
  const bool seen = session_->autopilotVersion() > 0;
  if (autopilot_dock_->isHidden() == seen) autopilot_dock_->setVisible(seen);
  const AutopilotPanel& p = autopilot_->panel();
  if (p.present) {
    autopilot_label_->setText(QString::fromStdString(p.headline));
    autopilot_label_->setToolTip(
        QString::fromStdString(protocol::describe(*session_->autopilot())));
    setStyleIfChanged(autopilot_label_,
                      QString("QLabel { font-size: 11pt; font-weight: bold; color: white; "
                              "background: %1; padding: 2px 8px; border-radius: 3px; }")
                          .arg(panelLevelBackground(p.headline_level)));
  }
  if (autopilot_label_->isHidden() == p.present) autopilot_label_->setVisible(p.present);
}

void MainWindow::applyConfig() {
  const std::string& yaml = session_->config()->yaml;
  if (auto rig = rigFromAgentConfig(yaml)) {
    rig_ = rig.value();
    trajectory_->setRig(rig_);
  }
  if (auto g = gainsFromAgentConfig(yaml)) gains_->setAgentGains(g.value(), config_reason_);
  params_->setAgentConfig(yaml);
  if (auto flat = flattenConfig(yaml); flat && flat.value().count("link.gain_max"))
    gains_->setGainMax(std::strtod(flat.value().at("link.gain_max").c_str(), nullptr));
  if (auto m = envelopeFromAgentConfig(yaml)) {
    envelope_model_ = m.value();
    envelope_.emplace(envelope_model_->envelope());
  } else {
    envelope_model_.reset();
    envelope_.reset();
    statusBar()->showMessage(
        tr("visible region not shown: %1").arg(QString::fromStdString(m.error())), 15000);
  }
  trajectory_->setEnvelope(envelope_model_);
  checked_.reset();
  config_recorded_ = false;
  config_reason_.clear();
}

void MainWindow::checkTarget() {
  const std::optional<SetpointPose> target = commands_->typedTarget();
  const auto& latest = session_->store().latest();
  std::optional<SetpointPose> from;
  if (latest) from = setpointOf(*latest);
  // Checked again when the typed target changes, or the set-point has moved 5 cm or turned
  // 2 deg since (a slewing set-point would otherwise ask for a check every frame).
  auto near = [](const std::optional<SetpointPose>& a, const std::optional<SetpointPose>& b,
                 double metres, double radians) {
    if (a.has_value() != b.has_value()) return false;
    return !a || ((a->position_m - b->position_m).norm() <= metres &&
                  std::abs(wrapAngle(a->yaw_rad - b->yaw_rad)) <= radians);
  };
  if (checked_ && near(checked_->first, target, 1e-6, 1e-6) &&
      near(checked_->second, from, 0.05, degToRad(2.0)))
    return;
  checked_ = std::make_pair(target, from);
  if (!target) {
    commands_->setEnvelopeVerdict({}, false);
    trajectory_->setTarget(std::nullopt, false);
    return;
  }
  if (!envelope_ || !from) {
    commands_->setEnvelopeVerdict(
        envelope_ ? tr("Visible region: no set-point from the agent yet.") : QString(), false);
    trajectory_->setTarget(target, false);
    return;
  }
  const auto verdict = gs::checkTarget(*envelope_model_, *envelope_, *from, *target);
  QString text;
  if (!verdict)
    text = tr("The pattern stays in view all the way from the current set-point.");
  else if (envelope_model_->enabled)
    text = tr("The agent would refuse this target: %1").arg(QString::fromStdString(*verdict));
  else
    text = tr("The pattern would leave the view (the agent's envelope check is off): %1")
               .arg(QString::fromStdString(*verdict));
  const bool changed = text != shown_verdict_;
  shown_verdict_ = text;
  commands_->setEnvelopeVerdict(text, verdict.has_value());
  // On a small screen the panel scrolls: bring a new verdict into view once it is laid out.
  if (changed)
    QTimer::singleShot(
        0, this, [this] { commands_scroll_->ensureWidgetVisible(commands_->verdictLabel()); });
  trajectory_->setTarget(target, verdict.has_value());
}

void MainWindow::updateEvents() {
  if (session_->eventsVersion() == events_seen_) return;
  const std::uint64_t fresh = session_->eventsVersion() - events_seen_;
  events_seen_ = session_->eventsVersion();
  const auto& events = session_->events();
  const std::size_t n = std::min<std::size_t>(events.size(), fresh);
  for (std::size_t i = events.size() - n; i < events.size(); ++i) {
    const EventFolder::Change c = event_folder_.add(events[i]);
    if (c.dropped_front) events_->removeRow(0);
    const EventRow& r = event_folder_.rows()[c.row];
    const int row = static_cast<int>(c.row);
    if (c.added) {
      const LoggedEvent& e = r.first;
      events_->insertRow(row);
      auto* t = new QTableWidgetItem(
          QString::number(static_cast<double>(e.event.time_us) * 1e-6, 'f', 2));
      const char* severity = protocol::toString(e.event.severity);
      auto* s = new QTableWidgetItem(e.local     ? QString("gs %1").arg(severity)
                                     : e.vehicle ? QString("vehicle %1").arg(severity)
                                                 : QString(severity));
      auto* x = new QTableWidgetItem(QString::fromStdString(e.event.text));
      x->setToolTip(x->text());
      const QColor colour = severityColour(e.event.severity, palette());
      for (auto* item : {t, s, x}) item->setForeground(colour);
      events_->setItem(row, 0, t);
      events_->setItem(row, 1, s);
      events_->setItem(row, 2, x);
    } else if (QTableWidgetItem* x = events_->item(row, 2)) {
      x->setText(QString("%1   x%2, last at %3 s")
                     .arg(QString::fromStdString(r.first.event.text))
                     .arg(r.count)
                     .arg(static_cast<double>(r.last_time_us) * 1e-6, 0, 'f', 2));
    }
  }
  events_->scrollToBottom();
}

void MainWindow::updateStatusBar() {
  const LinkStatus& l = session_->link();
  QString colour = "#6c757d";
  QString text = QString::fromUtf8(toString(l.state));
  if (replay_) {
    colour = "#1f6fd1";
    text = tr("REPLAY");
  } else if (!link_) {
    text = tr("disconnected");
  } else if (l.state == LinkStatus::State::kConnected) {
    colour = "#1e9e48";
    text = l.simulating ? tr("connected (simulator)") : tr("connected");
  } else if (l.state == LinkStatus::State::kLost) {
    colour = "#c81e1e";
  } else if (l.state == LinkStatus::State::kConnecting) {
    // Not up yet: the diagnosis's name (the banner above the views says the rest).
    const bool waiting = l.diagnosis == protocol::AgentLinkStatus::kConnecting;
    colour = waiting ? "#d9822b" : "#c81e1e";
    text = waiting ? tr("connecting...")
                   : QString::fromUtf8(protocol::toString(l.diagnosis)).toUpper().replace('_', ' ');
  }
  link_label_->setText(text);
  QString tip = QString::fromStdString(l.diagnosis_text);
  if (l.session_id)
    tip += tr("\nagent session %1").arg(QString::number(*l.session_id, 16).rightJustified(16, '0'));
  if (l.config_version) tip += tr(", configuration version %1").arg(*l.config_version);
  link_label_->setToolTip(tip.trimmed());
  setStyleIfChanged(link_label_,
                    QString("QLabel { font-size: 11pt; font-weight: bold; color: white; "
                            "background: %1; padding: 2px 8px; border-radius: 3px; }")
                        .arg(colour));
  const bool live = link_ && l.state != LinkStatus::State::kDisconnected;
  // Why the link is not up (no agent there, another key, stamps, silence), persistently
  // above the views while it is not.
  const bool diagnose = live && !replay_ && l.diagnosis != protocol::AgentLinkStatus::kConnected;
  // A bad address or key file stops the link before it starts: said here until it is fixed
  // (a connection that starts), not as a passing status-bar message.
  const bool error = !connection_error_.isEmpty() && !link_ && !replay_;
  if (error) {
    diagnosis_label_->setText(connection_error_);
    setStyleIfChanged(diagnosis_label_,
                      "QLabel { background: #b3261e; color: white; font-size: 12pt; "
                      "font-weight: bold; padding: 5px 10px; border-radius: 3px; }");
  } else if (diagnose) {
    const bool connecting = l.diagnosis == protocol::AgentLinkStatus::kConnecting;
    diagnosis_label_->setText(l.diagnosis_text.empty() ? tr("connecting...")
                                                       : QString::fromStdString(l.diagnosis_text));
    setStyleIfChanged(diagnosis_label_,
                      QString("QLabel { background: %1; color: white; font-size: 12pt; "
                              "font-weight: bold; padding: 5px 10px; border-radius: 3px; }")
                          .arg(connecting ? "#d9822b" : "#b3261e"));
  }
  diagnosis_label_->setVisible(diagnose || error);
  // The agent's counters: what it dropped, by reason.
  if (live && l.agent_link_stats) {
    const std::string drops = describeDrops(*l.agent_link_stats);
    drops_label_->setText(QString::fromStdString(drops));
    drops_label_->setToolTip(QString::fromStdString(describeAgentCounters(*l.agent_link_stats)));
    const auto& dropped = l.agent_link_stats->dropped;
    const bool any = std::any_of(dropped.begin(), dropped.end(), [](auto n) { return n > 0; });
    setStyleIfChanged(drops_label_,
                      QString("QLabel { font-size: 11pt; padding: 0 6px; color: %1; }")
                          .arg(any ? "#b35c00" : "#495057"));
  }
  drops_label_->setVisible(live && l.agent_link_stats.has_value());
  rate_label_->setText(live ? tr("%1 msg/s").arg(l.state_rate_hz, 0, 'f', 0) : tr("- msg/s"));
  loss_label_->setText(live ? tr("loss %1 %").arg(l.loss_percent, 0, 'f', 1) : tr("loss -"));
  rtt_label_->setText(live && l.rtt_ms >= 0 ? tr("RTT %1 ms").arg(l.rtt_ms, 0, 'f', 1)
                                            : tr("RTT -"));
  heartbeat_label_->setText(live && l.since_heartbeat_s >= 0
                                ? tr("heartbeat %1 s ago").arg(l.since_heartbeat_s, 0, 'f', 1)
                                : tr("no heartbeat"));
  if (recorder_) {
    const auto s = static_cast<long long>(recorder_->nowUs() / 1000000);
    rec_label_->setText(
        QString("REC %1:%2").arg(s / 60, 2, 10, QChar('0')).arg(s % 60, 2, 10, QChar('0')));
  }
  rec_label_->setVisible(recorder_ != nullptr);
  const auto fs = session_->flightState();
  const bool stale = link_ && !replay_ && dataStale(*session_);
  const QString flight_text = flightStateText(fs, stale);
  if (flight_label_->text() != flight_text) flight_label_->setText(flight_text);
  setStyleIfChanged(flight_label_, flightStateStyle(fs, stale));
  for (StaleOverlay* o : stale_overlays_) o->setStale(stale);
  // Why a failsafe, crash or emergency stop happened, in the agent's words.
  const auto reason = stateReason(*session_);
  if (reason) {
    const QString text = QString::fromStdString(*reason);
    state_reason_label_->setText(
        state_reason_label_->fontMetrics().elidedText(text, Qt::ElideRight, 350));
    state_reason_label_->setToolTip(text);
    setStyleIfChanged(state_reason_label_,
                      "QLabel { color: white; background: #b3261e; font-weight: bold; "
                      "padding: 2px 8px; border-radius: 3px; }");
  }
  if (state_reason_label_->isHidden() == reason.has_value())
    state_reason_label_->setVisible(reason.has_value());
  const PreArmChecklist checklist = preArmChecklist(*session_, link_ != nullptr && !replay_);
  prearm_->setChecklist(checklist);
  // Nothing to arm in a replay: the checklist would only say "no link".
  if (prearm_->isHidden() != (replay_ != nullptr)) prearm_->setVisible(replay_ == nullptr);
  commands_->setPreArm(checklist);
}

namespace {
QString formatSeconds(double s) {
  const auto whole = static_cast<long long>(s);
  return QString("%1:%2.%3")
      .arg(whole / 60, 2, 10, QChar('0'))
      .arg(whole % 60, 2, 10, QChar('0'))
      .arg(static_cast<int>((s - static_cast<double>(whole)) * 10));
}
constexpr double kSpeeds[] = {0.25, 0.5, 1, 2, 4, 8};
}  // namespace

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  file->addAction(record_action_);
  auto* open = file->addAction(tr("&Open session..."));
  open->setObjectName("openSessionAction");
  open->setShortcut(QKeySequence::Open);
  connect(open, &QAction::triggered, this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, tr("Open session"), sessionFolder(),
                                                   tr("Sessions (*.ppsession);;All files (*)"));
    if (f.isEmpty()) return;
    QSettings().setValue("session/folder", QFileInfo(f).absolutePath());
    openSession(f);
  });
  auto* browse_logs = file->addAction(tr("&Browse logs..."));
  browse_logs->setObjectName("browseLogsAction");
  browse_logs->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_L));
  browse_logs->setToolTip(tr("Sessions and onboard logs: open one, compare two"));
  connect(browse_logs, &QAction::triggered, this, [this] {
    LogBrowser* b = logBrowser();
    b->rescan();
    b->show();
    b->raise();
  });
  auto* close = file->addAction(tr("&Close replay"));
  close->setObjectName("closeReplayAction");
  connect(close, &QAction::triggered, this, &MainWindow::closeReplay);
  file->addSeparator();
  auto add_export = [&](const QString& text, ExportKind kind) {
    auto* a = file->addAction(text);
    connect(a, &QAction::triggered, this, [this, kind] { exportFromMenu(kind); });
  };
  add_export(tr("Export &CSV..."), ExportKind::kCsv);
  add_export(tr("Export &MCAP..."), ExportKind::kMcap);
  add_export(tr("Export r&eport..."), ExportKind::kReport);
  file->addSeparator();
  auto* quit = file->addAction(tr("&Quit"));
  quit->setObjectName("quitAction");
  quit->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Q));
  connect(quit, &QAction::triggered, this, &QWidget::close);

  // View: every dock, to bring back one that was closed or hidden.
  view_menu_ = menuBar()->addMenu(tr("&View"));
  view_menu_->setObjectName("viewMenu");
  for (QDockWidget* d : findChildren<QDockWidget*>()) view_menu_->addAction(d->toggleViewAction());

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  auto* shortcuts = help->addAction(tr("&Keyboard shortcuts"));
  shortcuts->setObjectName("shortcutsAction");
  shortcuts->setShortcut(QKeySequence::HelpContents);
  connect(shortcuts, &QAction::triggered, this, [this] { showHelp(false); });
  auto* about = help->addAction(tr("&About pingpose-gs"));
  about->setObjectName("aboutAction");
  connect(about, &QAction::triggered, this, [this] { showHelp(true); });
}

void MainWindow::showHelp(bool about) {
  // Not modal: the window keeps updating (and E-STOP keeps working) behind it.
  auto* box = new QMessageBox(this);
  box->setObjectName(about ? "aboutDialog" : "shortcutsDialog");
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->setWindowTitle(about ? tr("About pingpose-gs") : tr("Keyboard shortcuts"));
  box->setTextFormat(Qt::RichText);
  box->setText(about ? aboutText(session_->link(), link_ != nullptr) : shortcutsText(*this));
  box->setStandardButtons(QMessageBox::Close);
  box->setModal(false);
  box->show();
}

void MainWindow::addPanel(QDockWidget* dock) {
  dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetClosable);
  addDockWidget(Qt::BottomDockWidgetArea, dock);
  tabifyDockWidget(panel_anchor_, dock);
  if (view_menu_) view_menu_->addAction(dock->toggleViewAction());
}

void MainWindow::buildReplayBar() {
  addToolBarBreak();
  replay_bar_ = addToolBar(tr("Replay"));
  replay_bar_->setObjectName("replayToolBar");
  replay_bar_->setMovable(false);
  auto* prev = new QPushButton(tr("|< event"));
  prev->setObjectName("previousEventButton");
  prev->setToolTip(tr("Jump to the previous event"));
  replay_bar_->addWidget(prev);
  play_button_ = new QPushButton(tr("Play"));
  play_button_->setObjectName("playButton");
  play_button_->setMinimumWidth(70);
  replay_bar_->addWidget(play_button_);
  auto* next = new QPushButton(tr("event >|"));
  next->setObjectName("nextEventButton");
  next->setToolTip(tr("Jump to the next event"));
  replay_bar_->addWidget(next);
  speed_combo_ = new QComboBox;
  speed_combo_->setObjectName("speedCombo");
  for (double v : kSpeeds) speed_combo_->addItem(QString("%1x").arg(v), v);
  speed_combo_->setCurrentIndex(2);
  replay_bar_->addWidget(speed_combo_);
  timeline_ = new QSlider(Qt::Horizontal);
  timeline_->setObjectName("timelineSlider");
  timeline_->setMinimumWidth(400);
  replay_bar_->addWidget(timeline_);
  replay_time_label_ = new QLabel;
  replay_time_label_->setObjectName("replayTimeLabel");
  replay_time_label_->setMinimumWidth(160);
  replay_bar_->addWidget(replay_time_label_);
  replay_bar_->hide();

  connect(play_button_, &QPushButton::clicked, this, [this] {
    if (!replay_) return;
    if (replay_->playing())
      replay_->pause();
    else
      replay_->play();
    replay_clock_->restart();
    updateReplayBar();
  });
  connect(prev, &QPushButton::clicked, this, [this] {
    if (replay_ && !replay_->previousEvent())
      statusBar()->showMessage(tr("no earlier event"), 3000);
  });
  connect(next, &QPushButton::clicked, this, [this] {
    if (!replay_) return;
    if (!replay_->nextEvent()) statusBar()->showMessage(tr("no later event"), 3000);
    force_redraw_ = true;
  });
  connect(speed_combo_, &QComboBox::currentIndexChanged, this, [this](int i) {
    if (replay_ && i >= 0) replay_->setSpeed(speed_combo_->itemData(i).toDouble());
  });
  // The slider's value is milliseconds since the session's start.
  connect(timeline_, &QSlider::valueChanged, this, [this](int ms) {
    if (!replay_) return;
    // The end is not a whole millisecond: the slider's maximum means the last record.
    replay_->seek(ms >= timeline_->maximum()
                      ? replay_->endUs()
                      : replay_->startUs() + static_cast<std::uint64_t>(ms) * 1000);
    force_redraw_ = true;  // statistics too, not only at their 2 Hz
  });
}

void MainWindow::updateReplayBar() {
  if (!replay_) return;
  const QSignalBlocker block(timeline_);
  timeline_->setValue(static_cast<int>((replay_->timeUs() - replay_->startUs()) / 1000));
  play_button_->setText(replay_->playing() ? tr("Pause") : tr("Play"));
  // Agent time first: the plots' time axis (one axis for the timeline and the plots).
  const auto agent_s =
      agent_timeline_ ? agent_timeline_->agentSecondsAt(replay_->timeUs()) : std::nullopt;
  const QString session_text = QString("%1 / %2").arg(
      formatSeconds(static_cast<double>(replay_->timeUs() - replay_->startUs()) * 1e-6),
      formatSeconds(static_cast<double>(replay_->endUs() - replay_->startUs()) * 1e-6));
  replay_time_label_->setText(
      agent_s ? tr("t = %1 s   (%2)").arg(*agent_s, 0, 'f', 1).arg(session_text) : session_text);
  replay_time_label_->setToolTip(
      tr("agent time of the playback position (the plots' axis), then the position in the "
         "recording / its length"));
}

bool MainWindow::seekToEventRow(int row) {
  if (!replay_ || !agent_timeline_ || row < 0 ||
      row >= static_cast<int>(event_folder_.rows().size()))
    return false;
  const double t_s =
      static_cast<double>(event_folder_.rows()[static_cast<std::size_t>(row)].first.event.time_us) *
      1e-6;
  const auto at = agent_timeline_->sessionUsAt(t_s, replay_->timeUs());
  if (!at) return false;
  replay_->seek(*at);
  workspace_->setCursorTime(t_s);
  force_redraw_ = true;
  onFrame();
  return true;
}

LogBrowser* MainWindow::logBrowser() {
  if (!log_browser_) {
    log_browser_ = new LogBrowser(this);
    log_browser_->setFolders(sessionFolder(),
                             QSettings()
                                 .value("logs/onboard_folder",
                                        QString::fromStdString(session::defaultOnboardLogFolder()))
                                 .toString());
    connect(log_browser_, &LogBrowser::openRequested, this,
            [this](const QString& path) { openSession(path); });
    connect(log_browser_, &LogBrowser::compareRequested, this,
            [this](const QString& base, const QString& overlay) {
              if (!base.isEmpty() && !openSession(base)) return;
              compareWith(overlay);
            });
    connect(log_browser_, &QDialog::finished, this,
            [this] { QSettings().setValue("logs/onboard_folder", log_browser_->onboardFolder()); });
  }
  return log_browser_;
}

bool MainWindow::compareWith(const QString& path) {
  auto run = loadOverlay(path.toStdString());
  if (!run) {
    statusBar()->showMessage(tr("cannot compare: %1").arg(QString::fromStdString(run.error())),
                             15000);
    return false;
  }
  workspace_->setOverlay(run.value());
  showWorkspace();
  statusBar()->showMessage(tr("overlaying %1 (faint traces), aligned at the first take-off")
                               .arg(QFileInfo(path).fileName()),
                           10000);
  return true;
}

void MainWindow::showWorkspace() {
  views_->setCurrentWidget(workspace_);
  force_redraw_ = true;
}

void MainWindow::resetView() {
  session_ = std::make_unique<GroundSession>();
  commands_->clearResults();  // answers of another session are not this one's
  sim_panel_->clearResults();
  events_->setRowCount(0);
  event_folder_.clear();
  events_seen_ = 0;
  thumbnail_drawn_ = 0;
  config_seen_ = 0;
  schema_seen_ = 0;
  gain_marks_time_ = ~std::uint64_t{0};
  force_redraw_ = true;
}

QString MainWindow::sessionFolder() const {
  return QSettings().value("session/folder", QDir::homePath() + "/pingpose-sessions").toString();
}

bool MainWindow::startRecording(const QString& path) {
  if (recorder_) return true;
  if (replay_) {
    statusBar()->showMessage(tr("cannot record while replaying a session"), 10000);
    record_action_->setChecked(false);
    return false;
  }
  QString file = path;
  if (file.isEmpty()) {
    const QString folder = sessionFolder();
    QDir().mkpath(folder);
    file = QDir(folder).filePath(
        QString::fromStdString(defaultSessionFileName(std::chrono::system_clock::now())));
  }
  session::Metadata metadata =
      groundStationMetadata(address_edit_->text().toStdString(), std::chrono::system_clock::now());
  auto writer = gs::startRecording(file.toStdString(), metadata);
  if (!writer) {
    statusBar()->showMessage(tr("not recording: %1").arg(QString::fromStdString(writer.error())),
                             15000);
    record_action_->setChecked(false);
    return false;
  }
  recorder_ = writer.value();
  session_path_ = file;
  config_recorded_ = false;
  if (link_) link_->setRecorder(recorder_);
  record_action_->setChecked(true);
  note_edit_->setEnabled(true);
  statusBar()->showMessage(tr("recording to %1").arg(file), 5000);
  updateStatusBar();
  return true;
}

void MainWindow::stopRecording() {
  if (!recorder_) return;
  if (link_) link_->setRecorder(nullptr);
  recorder_->close();
  const auto error = recorder_->lastError();
  recorder_.reset();
  if (record_action_) record_action_->setChecked(false);
  if (note_edit_) note_edit_->setEnabled(false);
  if (statusBar())
    statusBar()->showMessage(
        error ? tr("recording stopped with an error: %1").arg(QString::fromStdString(*error))
              : tr("recorded %1").arg(session_path_),
        10000);
  if (rec_label_) rec_label_->hide();
}

bool MainWindow::addNote(const QString& text) {
  if (!recorder_ || text.trimmed().isEmpty()) return false;
  return recorder_->writeNote(recorder_->nowUs(), text.trimmed().toStdString());
}

bool MainWindow::openSession(const QString& path) {
  auto reader = session::SessionReader::open(path.toStdString());
  if (!reader) {
    statusBar()->showMessage(
        tr("cannot open %1: %2").arg(path, QString::fromStdString(reader.error())), 15000);
    return false;
  }
  stopRecording();
  if (link_) disconnectFromAgent();
  replay_ = std::make_unique<ReplaySource>(reader.value());
  agent_timeline_ = std::make_unique<AgentTimeline>(*reader.value());
  replay_->setSpeed(speed_combo_->currentData().toDouble());
  if (!replay_clock_) replay_clock_ = std::make_unique<QElapsedTimer>();
  replay_clock_->start();
  session_path_ = path;
  resetView();
  {
    const QSignalBlocker block(timeline_);
    timeline_->setRange(0, static_cast<int>((replay_->endUs() - replay_->startUs()) / 1000));
    timeline_->setPageStep(10000);
    timeline_->setSingleStep(1000);
  }
  replay_bar_->show();
  // The bar adds a row: the window must not grow past the screen's bottom.
  QTimer::singleShot(0, this, &MainWindow::fitToScreen);
  commands_->setEnabled(false);
  gains_->setEnabled(false);
  params_->setEnabled(false);
  record_action_->setEnabled(false);
  address_edit_->setEnabled(false);
  key_edit_->setEnabled(false);
  const session::SessionReader& r = *reader.value();
  QString issues;
  if (!r.clean())
    issues = tr(" (%1 damaged regions skipped: %2)")
                 .arg(r.issues().size())
                 .arg(QString::fromStdString(r.issues().front().message));
  statusBar()->showMessage(tr("replaying %1%2").arg(path, issues), 15000);
  setWindowTitle(QString("pingpose-gs  replay %1").arg(QFileInfo(path).fileName()));
  onFrame();
  updateStatusBar();
  return true;
}

void MainWindow::closeReplay() {
  if (!replay_) return;
  replay_.reset();
  agent_timeline_.reset();
  replay_bar_->hide();
  commands_->setEnabled(true);
  gains_->setEnabled(true);
  params_->setEnabled(true);
  record_action_->setEnabled(true);
  address_edit_->setEnabled(true);
  key_edit_->setEnabled(true);
  resetView();
  setWindowTitle("pingpose-gs");
  updateStatusBar();
}

ExportRunner* MainWindow::exportSession(ExportKind kind, const QString& path, bool overwrite) {
  std::shared_ptr<const session::SessionReader> reader;
  if (replay_) {
    reader = replay_->reader();
  } else if (!session_path_.isEmpty()) {
    if (recorder_) recorder_->flush();  // export what was recorded so far
    auto r = session::SessionReader::open(session_path_.toStdString());
    if (!r) {
      statusBar()->showMessage(QString::fromStdString(r.error()), 15000);
      return nullptr;
    }
    reader = r.value();
  } else {
    statusBar()->showMessage(tr("nothing to export: record or open a session first"), 10000);
    return nullptr;
  }
  auto* runner = new ExportRunner(reader, kind, path, overwrite, this);
  auto* progress = new QProgressDialog(tr("Exporting %1 to %2").arg(toString(kind), path),
                                       tr("Cancel"), 0, 1000, this);
  progress->setObjectName("exportProgress");
  progress->setWindowModality(Qt::WindowModal);
  progress->setMinimumDuration(300);
  progress->setAutoClose(false);
  progress->setAutoReset(false);
  progress->setValue(0);
  connect(runner, &ExportRunner::progressChanged, progress,
          [progress](double f) { progress->setValue(static_cast<int>(f * 1000)); });
  connect(progress, &QProgressDialog::canceled, runner, &ExportRunner::cancel);
  connect(
      runner, &ExportRunner::finished, this,
      [this, runner, progress](bool ok, const QString& message) {
        last_export_ = ExportOutcome{runner->kind(), runner->path(), ok, message, runner->stats()};
        progress->deleteLater();
        statusBar()->showMessage(message, 15000);
        runner->deleteLater();
      });
  runner->start();
  return runner;
}

void MainWindow::exportFromMenu(ExportKind kind) {
  const QString base = session_path_.isEmpty() ? sessionFolder()
                                               : QFileInfo(session_path_).absolutePath() + "/" +
                                                     QFileInfo(session_path_).completeBaseName();
  QString path;
  switch (kind) {
    case ExportKind::kCsv:
      path = QFileDialog::getSaveFileName(this, tr("Export CSV into a new folder"), base + "-csv");
      break;
    case ExportKind::kMcap:
      path = QFileDialog::getSaveFileName(this, tr("Export MCAP"), base + ".mcap",
                                          tr("MCAP (*.mcap)"));
      break;
    case ExportKind::kReport:
      path = QFileDialog::getSaveFileName(this, tr("Export report"), base + "-report.md",
                                          tr("Markdown (*.md)"));
      break;
  }
  if (path.isEmpty()) return;
  // The file dialog has asked before replacing a file; a CSV folder is asked for here.
  bool overwrite = kind != ExportKind::kCsv;
  if (kind == ExportKind::kCsv && session::refuseExisting(path.toStdString(), false)) {
    if (!confirm_(tr("Export CSV"), tr("%1 exists and is not empty. Write the export over the "
                                       "files in it?")
                                        .arg(path)))
      return;
    overwrite = true;
  }
  exportSession(kind, path, overwrite);
}

}  // namespace pingpose::gs::ui

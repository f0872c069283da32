#include "main_window.hpp"

#include <QAction>
#include <QDockWidget>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QTableWidget>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>

#include "camera_view.hpp"
#include "gains_panel.hpp"
#include "pingpose/gs/address.hpp"
#include "pingpose/gs/gains.hpp"
#include "pingpose/protocol/auth.hpp"
#include "plots_view.hpp"
#include "stats_panel.hpp"
#include "trajectory_view.hpp"

namespace pingpose::gs::ui {

namespace {

QString flightStateText(std::optional<protocol::FlightState> s) {
  if (!s) return QObject::tr("NO STATE");
  return QString::fromUtf8(protocol::toString(*s)).toUpper().replace('_', ' ');
}

QString flightStateStyle(std::optional<protocol::FlightState> s) {
  QString bg = "#888888";
  if (s) {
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
    }
  }
  return QString(
             "QLabel { background: %1; color: white; font-size: 20pt; font-weight: bold; "
             "padding: 2px 14px; border-radius: 4px; }")
      .arg(bg);
}

QColor severityColour(protocol::Severity s) {
  switch (s) {
    case protocol::Severity::kDebug:
      return QColor(130, 130, 130);
    case protocol::Severity::kInfo:
      return QColor(30, 30, 30);
    case protocol::Severity::kWarning:
      return QColor(190, 110, 0);
    case protocol::Severity::kError:
    case protocol::Severity::kCritical:
      return QColor(200, 20, 20);
  }
  return Qt::black;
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
  if (options.connect) connectToAgent(address, key);
  updateStatusBar();
}

MainWindow::~MainWindow() {
  if (link_) link_->stop();
}

void MainWindow::buildUi() {
  setWindowTitle("pingpose-gs");
  resize(1600, 1000);

  // --- Connection and emergency stop ---
  auto* bar = addToolBar(tr("Connection"));
  bar->setObjectName("connectionToolBar");
  bar->setMovable(false);
  bar->addWidget(new QLabel(tr(" Agent ")));
  address_edit_ = new QLineEdit;
  address_edit_->setObjectName("agentAddress");
  address_edit_->setPlaceholderText("HOST:PORT");
  address_edit_->setFixedWidth(170);
  bar->addWidget(address_edit_);
  bar->addWidget(new QLabel(tr("  Key file ")));
  key_edit_ = new QLineEdit;
  key_edit_->setObjectName("keyPath");
  key_edit_->setFixedWidth(280);
  bar->addWidget(key_edit_);
  auto* browse = new QPushButton(tr("..."));
  browse->setFixedWidth(30);
  bar->addWidget(browse);
  connect_button_ = new QPushButton(tr("Connect"));
  connect_button_->setObjectName("connectButton");
  connect_button_->setMinimumWidth(100);
  bar->addWidget(connect_button_);
  auto* spacer = new QWidget;
  spacer->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Preferred);
  bar->addWidget(spacer);
  estop_button_ = new QPushButton(tr("EMERGENCY STOP  (F12)"));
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

  // --- Centre: plots | camera + trajectory ---
  auto* splitter = new QSplitter(Qt::Horizontal);
  plots_ = new PlotsView;
  plots_->setObjectName("plotsView");
  splitter->addWidget(plots_);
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
  setCentralWidget(splitter);

  // --- Docks ---
  SendFn send = [this](const protocol::CommandBody& b) { return sendCommand(b); };
  commands_ = new CommandsPanel(send, &confirm_);
  commands_->setObjectName("commandsPanel");
  auto* commands_dock = new QDockWidget(tr("Commands"), this);
  commands_dock->setObjectName("commandsDock");
  commands_dock->setWidget(commands_);
  commands_dock->setFeatures(QDockWidget::DockWidgetMovable);
  addDockWidget(Qt::LeftDockWidgetArea, commands_dock);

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
  auto* events_dock = new QDockWidget(tr("Events"), this);
  events_dock->setObjectName("eventsDock");
  events_dock->setWidget(events_);
  events_dock->setFeatures(QDockWidget::DockWidgetMovable);
  addDockWidget(Qt::BottomDockWidgetArea, events_dock);

  stats_ = new StatsPanel;
  stats_->setObjectName("statsPanel");
  auto* stats_dock = new QDockWidget(tr("Statistics"), this);
  stats_dock->setObjectName("statsDock");
  stats_dock->setWidget(stats_);
  stats_dock->setFeatures(QDockWidget::DockWidgetMovable);
  addDockWidget(Qt::BottomDockWidgetArea, stats_dock);
  splitDockWidget(events_dock, stats_dock, Qt::Horizontal);

  gains_ = new GainsPanel(send);
  gains_->setObjectName("gainsPanel");
  auto* gains_dock = new QDockWidget(tr("Gains"), this);
  gains_dock->setObjectName("gainsDock");
  gains_dock->setWidget(gains_);
  gains_dock->setFeatures(QDockWidget::DockWidgetMovable);
  addDockWidget(Qt::BottomDockWidgetArea, gains_dock);
  tabifyDockWidget(stats_dock, gains_dock);
  stats_dock->raise();
  resizeDocks({events_dock}, {290}, Qt::Vertical);
  resizeDocks({events_dock, stats_dock}, {700, 900}, Qt::Horizontal);
  resizeDocks({commands_dock}, {330}, Qt::Horizontal);
  connect(gains_, &GainsPanel::fetchRequested, this,
          [this] { sendCommand(protocol::GetConfigCmd{}); });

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
  link_label_ = add("linkStateLabel", 150);
  rate_label_ = add("rateLabel", 110);
  loss_label_ = add("lossLabel", 100);
  rtt_label_ = add("rttLabel", 110);
  heartbeat_label_ = add("heartbeatLabel", 150);
  flight_label_ = new QLabel;
  flight_label_->setObjectName("flightStateLabel");
  flight_label_->setMinimumWidth(220);
  flight_label_->setAlignment(Qt::AlignCenter);
  sb->addPermanentWidget(flight_label_);
}

bool MainWindow::connectToAgent(const QString& address, const QString& key_path) {
  if (link_) disconnectFromAgent();
  const auto hp = parseHostPort(address.toStdString(), protocol::kDefaultPort);
  if (!hp) {
    statusBar()->showMessage(tr("agent address '%1' is not HOST:PORT").arg(address), 10000);
    link_label_->setText(tr("bad address"));
    return false;
  }
  LinkClientConfig c;
  c.agent_host = hp->host;
  c.agent_port = hp->port;
  c.key_path = key_path.toStdString();
  auto link = std::make_unique<LinkClient>(c);
  if (auto e = link->start()) {
    statusBar()->showMessage(QString::fromStdString(*e), 15000);
    link_label_->setText(tr("not connected"));
    link_label_->setToolTip(QString::fromStdString(*e));
    return false;
  }
  link_ = std::move(link);
  config_requested_ = false;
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
  // The rig and the gains come from the agent's configuration, asked for once linked.
  if (link_ && !config_requested_ && session_->link().state == LinkStatus::State::kConnected) {
    config_requested_ = true;
    sendCommand(protocol::GetConfigCmd{});
  }
  if (session_->configVersion() != config_seen_ && session_->config()) {
    config_seen_ = session_->configVersion();
    const std::string& yaml = session_->config()->yaml;
    if (auto rig = rigFromAgentConfig(yaml)) {
      rig_ = rig.value();
      trajectory_->setRig(rig_);
    }
    if (auto g = gainsFromAgentConfig(yaml)) gains_->setAgentGains(g.value());
  }
  if (session_->thumbnailVersion() != thumbnail_drawn_ && session_->thumbnail()) {
    thumbnail_drawn_ = session_->thumbnailVersion();
    const auto& th = *session_->thumbnail();
    camera_->setThumbnail(th, session_->stateNear(th.time_us), rig_);
  }
  const TelemetryStore& store = session_->store();
  plots_->refresh(store);
  if (frames_ % 2 == 0) trajectory_->refresh(store);
  if (frames_ % 15 == 0) stats_->refresh(store);
  commands_->refresh(*session_);
  gains_->refresh(*session_);
  updateEvents();
  if (frames_ % 3 == 0) updateStatusBar();
}

void MainWindow::updateEvents() {
  if (session_->eventsVersion() == events_seen_) return;
  const std::uint64_t fresh = session_->eventsVersion() - events_seen_;
  events_seen_ = session_->eventsVersion();
  const auto& events = session_->events();
  const std::size_t n = std::min<std::size_t>(events.size(), fresh);
  for (std::size_t i = events.size() - n; i < events.size(); ++i) {
    const LoggedEvent& e = events[i];
    const int row = events_->rowCount();
    events_->insertRow(row);
    auto* t =
        new QTableWidgetItem(QString::number(static_cast<double>(e.event.time_us) * 1e-6, 'f', 2));
    auto* s =
        new QTableWidgetItem(e.local ? QString("gs %1").arg(protocol::toString(e.event.severity))
                                     : QString(protocol::toString(e.event.severity)));
    auto* x = new QTableWidgetItem(QString::fromStdString(e.event.text));
    x->setToolTip(x->text());
    for (auto* item : {t, s, x}) item->setForeground(severityColour(e.event.severity));
    events_->setItem(row, 0, t);
    events_->setItem(row, 1, s);
    events_->setItem(row, 2, x);
  }
  while (events_->rowCount() > 2000) events_->removeRow(0);
  events_->scrollToBottom();
}

void MainWindow::updateStatusBar() {
  const LinkStatus& l = session_->link();
  QString colour = "#6c757d";
  QString text = QString::fromUtf8(toString(l.state));
  if (!link_) {
    text = tr("disconnected");
  } else if (l.state == LinkStatus::State::kConnected) {
    colour = "#1e9e48";
    text = l.simulating ? tr("connected (simulator)") : tr("connected");
  } else if (l.state == LinkStatus::State::kLost) {
    colour = "#c81e1e";
  } else if (l.state == LinkStatus::State::kConnecting) {
    colour = "#d9822b";
    text = tr("connecting...");
  }
  link_label_->setText(text);
  link_label_->setStyleSheet(
      QString("QLabel { font-size: 11pt; font-weight: bold; color: white; background: %1; "
              "padding: 2px 8px; border-radius: 3px; }")
          .arg(colour));
  const bool live = link_ && l.state != LinkStatus::State::kDisconnected;
  rate_label_->setText(live ? tr("%1 msg/s").arg(l.state_rate_hz, 0, 'f', 0) : tr("- msg/s"));
  loss_label_->setText(live ? tr("loss %1 %").arg(l.loss_percent, 0, 'f', 1) : tr("loss -"));
  rtt_label_->setText(live && l.rtt_ms >= 0 ? tr("RTT %1 ms").arg(l.rtt_ms, 0, 'f', 1)
                                            : tr("RTT -"));
  heartbeat_label_->setText(live && l.since_heartbeat_s >= 0
                                ? tr("heartbeat %1 s ago").arg(l.since_heartbeat_s, 0, 'f', 1)
                                : tr("no heartbeat"));
  const auto fs = session_->flightState();
  flight_label_->setText(flightStateText(fs));
  flight_label_->setStyleSheet(flightStateStyle(fs));
}

}  // namespace pingpose::gs::ui

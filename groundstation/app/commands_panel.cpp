#include "commands_panel.hpp"

#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QVBoxLayout>

#include "pingpose/gs/link_health.hpp"
#include "result_label.hpp"

namespace pingpose::gs::ui {

namespace {
constexpr double kDeg = 180.0 / 3.14159265358979323846;
}

QColor phaseColour(CommandPhase phase) {
  switch (phase) {
    case CommandPhase::kSent:
      return QColor(110, 110, 110);
    case CommandPhase::kInProgress:
      return QColor(30, 100, 200);
    case CommandPhase::kAccepted:
    case CommandPhase::kDone:
      return QColor(20, 140, 50);
    case CommandPhase::kRejected:
    case CommandPhase::kTimedOut:
      return QColor(200, 30, 30);
  }
  return Qt::black;
}

CommandsPanel::CommandsPanel(SendFn send_fn, ConfirmFn* confirm, QWidget* parent)
    : QWidget(parent), send_(std::move(send_fn)), confirm_(confirm) {
  auto* layout = new QVBoxLayout(this);
  auto* flight = new QGroupBox(tr("Flight"));
  auto* grid = new QGridLayout(flight);
  grid->setVerticalSpacing(3);
  grid->setColumnStretch(2, 1);
  int row = 0;
  auto add_button = [&](const QString& text, const char* name, protocol::CommandKind kind,
                        QWidget* extra = nullptr) {
    auto* b = new QPushButton(text);
    b->setObjectName(name);
    b->setMinimumHeight(26);
    grid->addWidget(b, row, 0);
    if (extra) grid->addWidget(extra, row, 1);
    grid->addWidget(statusLabel(kind), row, 2);
    ++row;
    return b;
  };
  QPushButton* arm = add_button(tr("Arm"), "armButton", protocol::CommandKind::kArm);
  QPushButton* disarm = add_button(tr("Disarm"), "disarmButton", protocol::CommandKind::kDisarm);
  take_off_height_ = new QDoubleSpinBox;
  take_off_height_->setObjectName("takeOffHeight");
  take_off_height_->setRange(0.0, 5.0);
  take_off_height_->setSingleStep(0.1);
  take_off_height_->setDecimals(2);
  take_off_height_->setValue(0.8);
  take_off_height_->setSuffix(" m");
  QPushButton* take_off = add_button(tr("Take-off"), "takeOffButton",
                                     protocol::CommandKind::kTakeOff, take_off_height_);
  QPushButton* land = add_button(tr("Land"), "landButton", protocol::CommandKind::kLand);
  QPushButton* hold = add_button(tr("Hold"), "holdButton", protocol::CommandKind::kHold);
  hold->setToolTip(tr("Hover where the vehicle is now"));
  reset_ = add_button(tr("Reset"), "resetButton", protocol::CommandKind::kReset);
  reset_->setToolTip(
      tr("Leave emergency_stopped or crashed (latched) for idle; also from idle or landed. The "
         "simulator puts the vehicle back at its start pose."));
  reset_->setEnabled(false);
  layout->addWidget(flight);

  auto* sp_box = new QGroupBox(tr("Setpoint (world frame)"));
  auto* form = new QGridLayout(sp_box);
  const char* names[4] = {"x", "y", "z", "yaw"};
  const char* objects[4] = {"setpointX", "setpointY", "setpointZ", "setpointYaw"};
  const double defaults[4] = {1.6, 0.0, 0.8, 180.0};
  for (int i = 0; i < 4; ++i) {
    sp_[i] = new QDoubleSpinBox;
    sp_[i]->setObjectName(objects[i]);
    // Wide ranges on purpose: the agent checks the flight volume and says why it refuses.
    sp_[i]->setRange(i == 3 ? -360 : -20, i == 3 ? 360 : 20);
    sp_[i]->setDecimals(i == 3 ? 1 : 2);
    sp_[i]->setSingleStep(i == 3 ? 5 : 0.1);
    sp_[i]->setSuffix(i == 3 ? QString::fromUtf8(" °") : QString(" m"));
    sp_[i]->setValue(defaults[i]);
    connect(sp_[i], &QDoubleSpinBox::valueChanged, this, [this] {
      if (filling_) return;
      target_typed_ = true;
      setpoint_ticket_ = 0;  // a new target: an answer to the previous one does not clear it
    });
    form->addWidget(new QLabel(names[i]), i / 2, (i % 2) * 2);
    form->addWidget(sp_[i], i / 2, (i % 2) * 2 + 1);
  }
  auto* sp_send = new QPushButton(tr("Send setpoint"));
  sp_send->setObjectName("setpointButton");
  // Two sources, each named for what it copies.
  auto* sp_current = new QPushButton(tr("From set-point"));
  sp_current->setObjectName("setpointFromCurrentButton");
  sp_current->setToolTip(tr("Fill in the agent's current set-point (where it holds the vehicle)"));
  auto* sp_pose = new QPushButton(tr("From pose"));
  sp_pose->setObjectName("setpointFromPoseButton");
  sp_pose->setToolTip(
      tr("Fill in the vehicle's current pose (the agent's estimate): position and yaw"));
  form->addWidget(sp_send, 2, 0, 1, 4);
  form->addWidget(sp_current, 3, 0, 1, 2);
  form->addWidget(sp_pose, 3, 2, 1, 2);
  form->addWidget(statusLabel(protocol::CommandKind::kSetSetpoint), 4, 0, 1, 4);
  verdict_ = new QLabel;
  verdict_->setObjectName("setpointEnvelopeWarning");
  verdict_->setWordWrap(true);
  verdict_->hide();
  form->addWidget(verdict_, 5, 0, 1, 4);
  layout->addWidget(sp_box);

  auto* log_box = new QGroupBox(tr("Command log"));
  auto* log_layout = new QVBoxLayout(log_box);
  log_ = new QListWidget;
  log_->setObjectName("commandLog");
  log_->setWordWrap(true);
  log_layout->addWidget(log_);
  layout->addWidget(log_box, 1);

  connect(arm, &QPushButton::clicked, this, [this] {
    QString text = tr("Arm the vehicle? The motors will start at idle.");
    const std::string problems = prearm_.problems();
    if (!problems.empty())
      text += tr("\n\nThe pre-arm checklist is not all green:\n%1")
                  .arg(QString::fromStdString(problems));
    if (!(*confirm_)(tr("Arm"), text)) return;
    send(protocol::ArmCmd{});
  });
  connect(disarm, &QPushButton::clicked, this, [this] { send(protocol::DisarmCmd{}); });
  connect(take_off, &QPushButton::clicked, this, [this] {
    const double h = take_off_height_->value();
    if (!(*confirm_)(tr("Take-off"), tr("Take off to %1 m?").arg(h, 0, 'f', 2))) return;
    send(protocol::TakeOffCmd{h});
  });
  connect(land, &QPushButton::clicked, this, [this] { send(protocol::LandCmd{}); });
  connect(hold, &QPushButton::clicked, this, [this] { send(protocol::HoldCmd{}); });
  connect(reset_, &QPushButton::clicked, this, [this] { send(protocol::ResetCmd{}); });
  connect(sp_send, &QPushButton::clicked, this, [this] {
    const std::uint64_t ticket = send_(protocol::SetSetpointCmd{
        sp_[0]->value(), sp_[1]->value(), sp_[2]->value(), sp_[3]->value() / kDeg});
    if (ticket == 0) showNotConnected(protocol::CommandKind::kSetSetpoint);
    setpoint_ticket_ = ticket;
  });
  connect(sp_current, &QPushButton::clicked, this, [this] {
    if (!last_session_ || !last_session_->store().latest()) return;
    setEditor(setpointOf(*last_session_->store().latest()));
    target_typed_ = false;
  });
  connect(sp_pose, &QPushButton::clicked, this, [this] {
    if (!last_session_ || !last_session_->store().latest()) return;
    const protocol::StateMessage& s = *last_session_->store().latest();
    if (!s.pose_valid) return;  // no pose to copy
    setEditor({Eigen::Vector3d(s.position_m[0], s.position_m[1], s.position_m[2]), s.rpy_rad[2]});
    // A typed target: differs from the set-point, so it is checked and drawn like one.
    target_typed_ = true;
    setpoint_ticket_ = 0;
  });
}

void CommandsPanel::setEditor(const SetpointPose& pose) {
  filling_ = true;
  for (int i = 0; i < 3; ++i) sp_[i]->setValue(pose.position_m[i]);
  sp_[3]->setValue(pose.yaw_rad * kDeg);
  filling_ = false;
}

std::optional<SetpointPose> CommandsPanel::typedTarget() const {
  if (!target_typed_) return std::nullopt;
  return SetpointPose{Eigen::Vector3d(sp_[0]->value(), sp_[1]->value(), sp_[2]->value()),
                      sp_[3]->value() / kDeg};
}

void CommandsPanel::setEnvelopeVerdict(const QString& text, bool refused) {
  verdict_->setText(text);
  verdict_->setStyleSheet(refused ? "QLabel { color: white; background: #b3261e; padding: 4px; "
                                    "border-radius: 3px; font-weight: bold; }"
                                  : "QLabel { color: rgb(20,120,40); }");
  verdict_->setVisible(!text.isEmpty());
}

QWidget* CommandsPanel::verdictLabel() const {
  return verdict_;
}

QWidget* CommandsPanel::statusLabel(protocol::CommandKind kind) {
  auto* l = new ResultLabel;
  l->setObjectName(QString("status_%1").arg(protocol::toString(kind)));
  l->setMinimumWidth(120);
  status_[kind] = l;
  return l;
}

void CommandsPanel::showNotConnected(protocol::CommandKind kind) {
  if (auto it = status_.find(kind); it != status_.end())
    it->second->setResult(tr("not connected"), phaseColour(CommandPhase::kRejected));
}

void CommandsPanel::send(const protocol::CommandBody& body) {
  if (send_(body) == 0) showNotConnected(protocol::Command{0, body}.kind());
}

void CommandsPanel::clearResults() {
  for (auto& [kind, label] : status_) label->setResult({});
  final_seen_.clear();
  hidden_.clear();
  shown_state_.reset();
  setpoint_ticket_ = 0;
  drawn_version_ = ~std::uint64_t{0};
  log_->clear();
  last_session_ = nullptr;
}

void CommandsPanel::refresh(const GroundSession& session) {
  last_session_ = &session;
  const auto state = session.flightState();
  reset_->setEnabled(resetAllowed(state));
  const CommandTracker& t = session.commands();
  const std::uint64_t now_us = session.store().latest() ? session.store().latest()->time_us : 0;
  bool moved_on = false;
  if (state != shown_state_) {
    // The state moved on: answers that were final well before the change are history.
    for (const auto& [kind, seen] : final_seen_) {
      if (now_us < seen.time_us + static_cast<std::uint64_t>(kResultKeptAfterChangeS * 1e6))
        continue;
      if (hidden_[kind] != seen.ticket) {
        hidden_[kind] = seen.ticket;
        moved_on = true;
      }
    }
    shown_state_ = state;
  }
  if (t.version() == drawn_version_ && !moved_on) return;
  drawn_version_ = t.version();
  if (setpoint_ticket_ != 0) {
    // The agent took the typed target as its set-point: nothing typed any more.
    if (const CommandRecord* r = t.find(setpoint_ticket_); r && isFinal(r->phase)) {
      if (r->phase == CommandPhase::kAccepted || r->phase == CommandPhase::kDone)
        target_typed_ = false;
      setpoint_ticket_ = 0;
    }
  }
  for (auto& [kind, label] : status_) {
    const CommandRecord* r = t.latest(kind);
    if (!r) {
      // None in this session (a replay, a restarted view): nothing carried over.
      if (!label->fullText().isEmpty() && label->fullText() != tr("not connected"))
        label->setResult({});
      continue;
    }
    if (isFinal(r->phase) && final_seen_[kind].ticket != r->ticket)
      final_seen_[kind] = {r->ticket, now_us};
    if (hidden_.count(kind) && hidden_[kind] == r->ticket) {
      label->setResult({});
      continue;
    }
    QString text = QString::fromUtf8(toString(r->phase));
    if (!r->reason.empty()) text += ": " + QString::fromStdString(r->reason);
    label->setResult(text, phaseColour(r->phase));
    label->setToolTip(QString::fromStdString(describe(*r)));
  }
  log_->clear();
  const auto& records = t.records();
  const std::size_t first = records.size() > 200 ? records.size() - 200 : 0;
  for (std::size_t i = records.size(); i-- > first;) {
    // The schema's pages (one command each, per agent session) are bookkeeping: only a
    // refused or unanswered one is worth a row.
    if (records[i].kind == protocol::CommandKind::kGetSchema &&
        records[i].phase == CommandPhase::kDone)
      continue;
    auto* item = new QListWidgetItem(QString::fromStdString(describe(records[i])));
    item->setForeground(phaseColour(records[i].phase));
    log_->addItem(item);
  }
}

}  // namespace pingpose::gs::ui

#include "gains_panel.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>

#include "pingpose/gs/parameters.hpp"

namespace pingpose::gs::ui {

namespace {
const char* kColumns[6] = {"kp", "ki", "kd", "out min", "out max", "I limit"};
const char* kKeys[6] = {"kp", "ki", "kd", "output_min", "output_max", "integral_limit"};
// Which axis each loop drives and its units (PROTOCOL.md 5.7; the agent's schema has the
// same units for control.AXIS.*): kp, ki, kd, then the output (limits and I limit).
struct LoopText {
  const char* drives;
  const char* units[4];
};
const LoopText kLoops[protocol::kAxisCount] = {
    {"lateral y -> roll angle", {"rad/m", "rad/(m s)", "rad s/m", "rad"}},
    {"forward x -> pitch angle", {"rad/m", "rad/(m s)", "rad s/m", "rad"}},
    {"heading -> yaw rate", {"1/s", "1/s^2", "-", "rad/s"}},
    {"height z -> thrust", {"N/m", "N/(m s)", "N s/m", "N"}},
};

double get(const AxisGains& g, int k) {
  const double v[6] = {g.kp, g.ki, g.kd, g.output_min, g.output_max, g.integral_limit};
  return v[k];
}
void set(AxisGains& g, int k, double v) {
  double* f[6] = {&g.kp, &g.ki, &g.kd, &g.output_min, &g.output_max, &g.integral_limit};
  *f[k] = v;
}
}  // namespace

bool confirmLargeGainSteps(ConfirmFn* confirm, const std::vector<std::string>& steps) {
  if (steps.empty()) return true;
  QString list;
  for (const auto& s : steps) list += QString::fromStdString(s) + "\n";
  return confirm && *confirm &&
         (*confirm)(QObject::tr("Large gain change"),
                    QObject::tr("These gains change by more than a factor of 2:\n%1\nSend them?")
                        .arg(list));
}

GainsPanel::GainsPanel(SendFn send, ConfirmFn* confirm, QWidget* parent)
    : QWidget(parent), send_(std::move(send)), confirm_(confirm) {
  auto* layout = new QVBoxLayout(this);
  auto* grid = new QGridLayout;
  grid->addWidget(new QLabel(tr("<b>loop</b>")), 0, 0);
  for (int k = 0; k < 6; ++k) {
    auto* h = new QLabel(QString("<b>%1</b>").arg(kColumns[k]));
    h->setAlignment(Qt::AlignCenter);
    grid->addWidget(h, 0, k + 1);
  }
  for (int a = 0; a < protocol::kAxisCount; ++a) {
    const auto axis = static_cast<protocol::Axis>(a);
    const LoopText& lt = kLoops[a];
    auto* name = new QLabel(QString("<b>%1</b> <small>%2</small><br><small>kp %3, ki %4, kd %5; "
                                    "out %6</small>")
                                .arg(protocol::toString(axis), lt.drives, lt.units[0], lt.units[1],
                                     lt.units[2], lt.units[3]));
    name->setObjectName(QString("gainLoop_%1").arg(protocol::toString(axis)));
    name->setToolTip(tr("the %1 loop: %2; kp in %3, ki in %4, kd in %5, limits in %6")
                         .arg(protocol::toString(axis), lt.drives, lt.units[0], lt.units[1],
                              lt.units[2], lt.units[3]));
    grid->addWidget(name, a + 1, 0);
    for (int k = 0; k < 6; ++k) {
      auto* f = new QDoubleSpinBox;
      f->setObjectName(QString("gain_%1_%2").arg(protocol::toString(axis)).arg(k));
      f->setDecimals(4);
      // Wider than what is valid, so that a typed "-5" shows as an error, not nothing.
      f->setRange(-1e6, 1e6);
      f->setSingleStep(k < 3 ? 0.05 : 0.1);
      f->setMinimumWidth(80);
      grid->addWidget(f, a + 1, k + 1);
      fields_[a][k] = f;
      connect(f, &QDoubleSpinBox::valueChanged, this, [this, a, k] { updateMark(a, k); });
    }
    auto* apply = new QPushButton(tr("Apply"));
    apply->setObjectName(QString("applyGains_%1").arg(protocol::toString(axis)));
    grid->addWidget(apply, a + 1, 7);
    status_[a] = new QLabel;
    status_[a]->setObjectName(QString("gainStatus_%1").arg(protocol::toString(axis)));
    status_[a]->setMinimumWidth(160);
    status_[a]->setWordWrap(true);
    grid->addWidget(status_[a], a + 1, 8);
    connect(apply, &QPushButton::clicked, this, [this, axis] { applyAxis(axis); });
  }
  grid->setColumnStretch(8, 1);
  layout->addLayout(grid);

  auto* buttons = new QHBoxLayout;
  auto* apply_all = new QPushButton(tr("Apply all"));
  apply_all->setObjectName("applyAllGains");
  auto* revert_b = new QPushButton(tr("Revert"));
  revert_b->setObjectName("revertGains");
  revert_b->setToolTip(tr("Back to the values the agent last accepted"));
  auto* fetch = new QPushButton(tr("Read from agent"));
  fetch->setObjectName("fetchGains");
  step_axis_ = new QComboBox;
  step_axis_->addItem(tr("all loops"), -1);
  for (int a = 0; a < protocol::kAxisCount; ++a)
    step_axis_->addItem(protocol::toString(static_cast<protocol::Axis>(a)), a);
  step_percent_ = new QDoubleSpinBox;
  step_percent_->setRange(1, 100);
  step_percent_->setValue(10);
  step_percent_->setSuffix(" %");
  auto* plus = new QPushButton(tr("+ step"));
  plus->setObjectName("gainStepUp");
  auto* minus = new QPushButton(tr("- step"));
  minus->setObjectName("gainStepDown");
  auto* save = new QPushButton(tr("Save preset..."));
  auto* load = new QPushButton(tr("Load preset..."));
  for (QWidget* w : std::initializer_list<QWidget*>{apply_all, revert_b, fetch})
    buttons->addWidget(w);
  buttons->addSpacing(16);
  buttons->addWidget(new QLabel(tr("kp/ki/kd of")));
  buttons->addWidget(step_axis_);
  buttons->addWidget(step_percent_);
  buttons->addWidget(plus);
  buttons->addWidget(minus);
  buttons->addSpacing(16);
  buttons->addWidget(save);
  buttons->addWidget(load);
  buttons->addStretch(1);
  layout->addLayout(buttons);
  message_ = new QLabel;
  message_->setObjectName("gainsMessage");
  layout->addWidget(message_);
  layout->addStretch(1);

  connect(apply_all, &QPushButton::clicked, this, [this] { applyAll(); });
  connect(revert_b, &QPushButton::clicked, this, [this] { revert(); });
  connect(fetch, &QPushButton::clicked, this, [this] { emit fetchRequested(); });
  connect(plus, &QPushButton::clicked, this, [this] { step(step_percent_->value()); });
  connect(minus, &QPushButton::clicked, this, [this] { step(-step_percent_->value()); });
  connect(save, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, tr("Save gain preset"), QString(),
                                                      tr("YAML (*.yaml *.yml)"));
    if (!path.isEmpty()) savePreset(path);
  });
  connect(load, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Load gain preset"), QString(),
                                                      tr("YAML (*.yaml *.yml)"));
    if (!path.isEmpty()) loadPreset(path);
  });
}

void GainsPanel::showMessage(const QString& text, bool error) {
  message_->setText(text);
  message_->setStyleSheet(error ? "color: rgb(200,30,30);" : "color: rgb(20,120,40);");
}

GainSet GainsPanel::editorGains() const {
  GainSet g;
  for (int a = 0; a < protocol::kAxisCount; ++a)
    for (int k = 0; k < 6; ++k) set(g.axes[static_cast<std::size_t>(a)], k, fields_[a][k]->value());
  return g;
}

void GainsPanel::setEditorGains(const GainSet& gains) {
  for (int a = 0; a < protocol::kAxisCount; ++a)
    for (int k = 0; k < 6; ++k)
      fields_[a][k]->setValue(get(gains.axes[static_cast<std::size_t>(a)], k));
}

double GainsPanel::shown(int axis, int field, double v) const {
  QDoubleSpinBox* f = fields_[axis][field];
  return f->valueFromText(f->textFromValue(v));
}

QString GainsPanel::fieldError(protocol::Axis axis, int k) const {
  const int a = static_cast<int>(axis);
  const double v = fields_[a][k]->value();
  const QString name = QString("%1.%2").arg(protocol::toString(axis), kKeys[k]);
  const QString typed = QString::number(v, 'g', 6);
  if ((k < 3 || k == 5) && v < 0) return tr("%1: must be >= 0, not %2").arg(name, typed);
  if (k < 3 && v > gain_max_)
    return tr("%1: must be <= %2 (link.gain_max), not %3")
        .arg(name, QString::number(gain_max_, 'g', 6), typed);
  if (k == 3 && !(v < fields_[a][4]->value())) return tr("%1: must be below output_max").arg(name);
  return {};
}

void GainsPanel::setGainMax(double gain_max) {
  gain_max_ = gain_max;
  for (int a = 0; a < protocol::kAxisCount; ++a)
    for (int k = 0; k < 6; ++k) updateMark(a, k);
}

void GainsPanel::updateMark(int a, int k) {
  const double agent = get(applied_.axes[static_cast<std::size_t>(a)], k);
  const bool marked = have_applied_ && fields_[a][k]->value() != shown(a, k, agent);
  const QString error = fieldError(static_cast<protocol::Axis>(a), k);
  marked_[a][k] = marked;
  // Red: not a value the agent takes; yellow: edited, not applied.
  fields_[a][k]->setStyleSheet(!error.isEmpty() ? "QDoubleSpinBox { background: #ff9c9c; }"
                               : marked         ? "QDoubleSpinBox { background: #ffe08a; }"
                                                : QString());
  QString tip = error;
  if (marked)
    tip += (tip.isEmpty() ? "" : "\n") +
           tr("edited, not applied (the agent has %1)").arg(agent, 0, 'g', 6);
  fields_[a][k]->setToolTip(tip);
  if (k == 4) updateMark(a, 3);  // output_min is checked against output_max
  if (!status_[a]) return;       // still being built
  if (!error.isEmpty()) {
    status_[a]->setText(error);
    status_[a]->setStyleSheet("color: rgb(200,30,30);");
  } else if (status_[a]->text().contains(
                 QString(protocol::toString(static_cast<protocol::Axis>(a))) + ".")) {
    status_[a]->clear();  // the error shown there is fixed
  }
}

bool GainsPanel::isMarked(protocol::Axis axis, int field) const {
  return marked_[static_cast<int>(axis)][field];
}

int GainsPanel::markedCount() const {
  int n = 0;
  for (const auto& axis : marked_)
    for (bool m : axis) n += m;
  return n;
}

void GainsPanel::setAgentGains(const GainSet& gains, const QString& reason) {
  // Fields the operator edited and has not applied keep the edit (and stay marked).
  GainSet next = gains;
  int kept = 0;
  if (have_applied_) {
    for (int a = 0; a < protocol::kAxisCount; ++a)
      for (int k = 0; k < 6; ++k)
        if (marked_[a][k]) {
          set(next.axes[static_cast<std::size_t>(a)], k, fields_[a][k]->value());
          ++kept;
        }
  }
  const bool changed = have_applied_ && !(applied_ == gains);
  applied_ = gains;
  have_applied_ = true;
  setEditorGains(next);
  for (int a = 0; a < protocol::kAxisCount; ++a)
    for (int k = 0; k < 6; ++k) updateMark(a, k);
  QString text = changed ? tr("gains updated from the agent") : tr("gains read from the agent");
  if (!reason.isEmpty()) text += QString(" (%1)").arg(reason);
  if (kept > 0) text += tr("; %n edit(s) not applied yet kept, marked yellow", "", kept);
  showMessage(text, false);
}

bool GainsPanel::applyAxis(protocol::Axis axis) {
  const int a = static_cast<int>(axis);
  const AxisGains g = editorGains().axes[static_cast<std::size_t>(a)];
  QString error;
  for (int k = 0; k < 6 && error.isEmpty(); ++k) error = fieldError(axis, k);
  if (error.isEmpty())
    if (auto e = g.validate()) error = QString::fromStdString(*e);
  if (!error.isEmpty()) {
    status_[a]->setText(tr("not sent: %1").arg(error));
    status_[a]->setStyleSheet("color: rgb(200,30,30);");
    return false;
  }
  // A large step of a gain (kp 6 -> 500) is asked about first: a typo must not fly.
  if (have_applied_) {
    GainSet after = applied_;
    after.axes[static_cast<std::size_t>(a)] = g;
    if (!confirmLargeGainSteps(confirm_, largeGainChanges(applied_, after))) {
      status_[a]->setText(tr("not sent: a change of more than x2 was not confirmed"));
      status_[a]->setStyleSheet("color: rgb(200,30,30);");
      return false;
    }
  }
  const std::uint64_t ticket = send_(toCommand(axis, g));
  if (ticket == 0) {
    status_[a]->setText(tr("not connected"));
    status_[a]->setStyleSheet("color: rgb(200,30,30);");
    return false;
  }
  in_flight_[ticket] = {axis, g};
  status_[a]->setText(tr("sent"));
  status_[a]->setStyleSheet("color: rgb(110,110,110);");
  return true;
}

void GainsPanel::applyAll() {
  for (int a = 0; a < protocol::kAxisCount; ++a) applyAxis(static_cast<protocol::Axis>(a));
}

void GainsPanel::revert() {
  setEditorGains(applied_);
  showMessage(tr("reverted to the gains the agent last accepted"), false);
}

void GainsPanel::step(double percent) {
  GainSet g = editorGains();
  const int which = step_axis_->currentData().toInt();
  for (int a = 0; a < protocol::kAxisCount; ++a)
    if (which < 0 || which == a)
      g.axes[static_cast<std::size_t>(a)] =
          scaleGains(g.axes[static_cast<std::size_t>(a)], percent);
  setEditorGains(g);
}

std::optional<std::string> GainsPanel::savePreset(const QString& path) {
  auto e = saveGainPreset(path.toStdString(), editorGains());
  showMessage(e ? QString::fromStdString(*e)
                : tr("saved %1 (kp, ki, kd, I limit; also pingpose-agent --config)").arg(path),
              e.has_value());
  return e;
}

std::optional<std::string> GainsPanel::loadPreset(const QString& path) {
  // A preset has no output limits (the agent's layout): the editor's stay.
  auto g = loadGainPreset(path.toStdString(), editorGains());
  if (!g) {
    showMessage(QString::fromStdString(g.error()), true);
    return g.error();
  }
  setEditorGains(g.value());
  showMessage(tr("loaded %1 (not applied yet)").arg(path), false);
  return std::nullopt;
}

void GainsPanel::refresh(const GroundSession& session) {
  const CommandTracker& t = session.commands();
  if (t.version() == drawn_version_) return;
  drawn_version_ = t.version();
  for (auto it = in_flight_.begin(); it != in_flight_.end();) {
    const CommandRecord* r = t.find(it->first);
    const int a = static_cast<int>(it->second.first);
    if (!r) {
      ++it;
      continue;
    }
    QString text = QString::fromUtf8(toString(r->phase));
    if (!r->reason.empty()) text += ": " + QString::fromStdString(r->reason);
    status_[a]->setText(text);
    const QColor c = phaseColour(r->phase);
    status_[a]->setStyleSheet(QString("color: rgb(%1,%2,%3); font-weight: bold;")
                                  .arg(c.red())
                                  .arg(c.green())
                                  .arg(c.blue()));
    if (r->phase == CommandPhase::kAccepted || r->phase == CommandPhase::kDone) {
      applied_.axes[static_cast<std::size_t>(a)] = it->second.second;
      for (int k = 0; k < 6; ++k) updateMark(a, k);
    }
    it = isFinal(r->phase) ? in_flight_.erase(it) : std::next(it);
  }
}

}  // namespace pingpose::gs::ui

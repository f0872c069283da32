#include "sim_panel.hpp"

#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>

#include "result_label.hpp"

namespace pingpose::gs::ui {

namespace {
constexpr double kDeg = 180.0 / 3.14159265358979323846;

QDoubleSpinBox* spin(const char* name, double lo, double hi, double value, int decimals,
                     const QString& suffix) {
  auto* s = new QDoubleSpinBox;
  s->setObjectName(name);
  s->setRange(lo, hi);
  s->setDecimals(decimals);
  s->setValue(value);
  s->setSuffix(suffix);
  return s;
}
}  // namespace

SimPanel::SimPanel(SendFn send_fn, QWidget* parent) : QWidget(parent), send_(std::move(send_fn)) {
  auto* outer = new QVBoxLayout(this);
  outer->setContentsMargins(6, 4, 6, 4);
  note_ = new QLabel;
  note_->setObjectName("simNote");
  note_->setWordWrap(true);
  outer->addWidget(note_);
  controls_ = new QWidget;
  auto* grid = new QGridLayout(controls_);
  grid->setContentsMargins(0, 0, 0, 0);
  grid->setVerticalSpacing(3);
  int row = 0;
  auto button = [&](const QString& text, const char* key, const QString& tip) {
    auto* b = new QPushButton(text);
    b->setObjectName(QString("sim_%1").arg(key));
    b->setToolTip(tip);
    auto* r = new ResultLabel;
    r->setObjectName(QString("simStatus_%1").arg(key));
    results_[key] = r;
    grid->addWidget(b, row, 0);
    grid->addWidget(r, row, 1, 1, 3);
    ++row;
    return b;
  };
  // Place: x, y, yaw, then the button.
  place_[0] = spin("simPlaceX", -20, 20, 1.6, 2, " m");
  place_[1] = spin("simPlaceY", -20, 20, 0.0, 2, " m");
  place_[2] = spin("simPlaceYaw", -360, 360, 180, 1, QString::fromUtf8(" °"));
  grid->addWidget(new QLabel(tr("x, y, yaw")), row, 0);
  for (int i = 0; i < 3; ++i) grid->addWidget(place_[i], row, 1 + i);
  ++row;
  QPushButton* place = button(tr("Place"), "place",
                              tr("Put the vehicle on the floor at x, y facing yaw (world frame "
                                 "W); a reset there, which also clears a crash. Motors off only."));
  QPushButton* start =
      button(tr("Back to start"), "reset",
             tr("Reset: the vehicle back on the floor at its start pose, crash cleared"));
  QPushButton* wind_on = button(tr("Wind on"), "wind_on", tr("The configured sim.wind again"));
  QPushButton* wind_off =
      button(tr("Wind off"), "wind_off", tr("Still air: no mean wind, turbulence or gusts"));
  gust_[0] = spin("simGustSpeed", 0.1, 10, 2.0, 1, " m/s");
  gust_[1] = spin("simGustDirection", -360, 360, 90, 0, QString::fromUtf8(" °"));
  gust_[2] = spin("simGustDuration", 0.1, 10, 1.5, 1, " s");
  gust_[1]->setToolTip(tr("The direction the gust blows towards, in W: 0 = +X, 90 = +Y"));
  grid->addWidget(new QLabel(tr("speed, to, for")), row, 0);
  for (int i = 0; i < 3; ++i) grid->addWidget(gust_[i], row, 1 + i);
  ++row;
  QPushButton* gust = button(tr("Gust"), "gust", tr("One gust now, 1 - cos profile"));
  outer->addWidget(controls_);
  outer->addStretch(1);

  connect(place, &QPushButton::clicked, this, [this] {
    protocol::SimulatorCmd c{protocol::SimAction::kPlace, place_[0]->value(), place_[1]->value(),
                             place_[2]->value() / kDeg};
    send(c, "place");
  });
  connect(start, &QPushButton::clicked, this, [this] { send(protocol::ResetCmd{}, "reset"); });
  connect(wind_on, &QPushButton::clicked, this,
          [this] { send(protocol::SimulatorCmd{protocol::SimAction::kWindOn}, "wind_on"); });
  connect(wind_off, &QPushButton::clicked, this,
          [this] { send(protocol::SimulatorCmd{protocol::SimAction::kWindOff}, "wind_off"); });
  connect(gust, &QPushButton::clicked, this, [this] {
    protocol::SimulatorCmd c;
    c.action = protocol::SimAction::kGust;
    c.speed_m_s = gust_[0]->value();
    c.direction_rad = gust_[1]->value() / kDeg;
    c.duration_s = gust_[2]->value();
    send(c, "gust");
  });
}

void SimPanel::send(const protocol::CommandBody& body, const char* key) {
  const std::uint64_t ticket = send_(body);
  tickets_[key] = ticket;
  if (ticket == 0)
    results_[key]->setResult(tr("not connected"), phaseColour(CommandPhase::kRejected));
  else
    results_[key]->setResult(tr("sent"), phaseColour(CommandPhase::kSent));
}

void SimPanel::clearResults() {
  tickets_.clear();
  for (auto& [key, label] : results_) label->setResult({});
}

void SimPanel::refresh(const GroundSession& session, bool live) {
  const LinkStatus& l = session.link();
  const bool up = live && l.state == LinkStatus::State::kConnected;
  const bool usable = up && l.simulating;
  controls_->setEnabled(usable);
  const QString note = !up            ? tr("Connect to an agent that flies the simulator.")
                       : l.simulating ? QString()
                                      : tr("The agent flies a real vehicle: no simulator.");
  if (note_->text() != note) note_->setText(note);
  note_->setVisible(!note.isEmpty());
  for (auto& [key, ticket] : tickets_) {
    if (ticket == 0) continue;
    const CommandRecord* r = session.commands().find(ticket);
    if (!r) continue;
    QString text = QString::fromUtf8(toString(r->phase));
    if (!r->reason.empty()) text += ": " + QString::fromStdString(r->reason);
    if (results_[key]->fullText() != text) results_[key]->setResult(text, phaseColour(r->phase));
  }
}

}  // namespace pingpose::gs::ui

#include "stats_panel.hpp"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QTableWidget>
#include <QVBoxLayout>

namespace pingpose::gs::ui {

namespace {
constexpr double kDeg = 180.0 / 3.14159265358979323846;
// Display factor per column: metres -> cm, radians -> degrees (the paper's units).
constexpr double kFactor[4] = {100, 100, 100, kDeg};

QTableWidgetItem* cell(const QString& text) {
  auto* i = new QTableWidgetItem(text);
  i->setTextAlignment(Qt::AlignCenter);
  return i;
}
}  // namespace

StatsPanel::StatsPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  auto* options = new QHBoxLayout;
  options->addWidget(new QLabel(tr("Last")));
  window_ = new QDoubleSpinBox;
  window_->setObjectName("statsWindow");
  window_->setRange(1, 36000);
  window_->setValue(30);
  window_->setSuffix(" s");
  window_->setDecimals(0);
  options->addWidget(window_);
  hovering_only_ = new QCheckBox(tr("hovering only"));
  hovering_only_->setChecked(true);
  options->addWidget(hovering_only_);
  truth_ = new QCheckBox(tr("against simulator truth"));
  truth_->setToolTip(
      tr("As the paper measures against motion capture; the estimate is used "
         "when there is no truth"));
  truth_->setChecked(true);
  options->addWidget(truth_);
  options->addStretch(1);
  layout->addLayout(options);

  table_ = new QTableWidget(2, 4);
  table_->setObjectName("statsTable");
  table_->setHorizontalHeaderLabels({"X [cm]", "Y [cm]", "Z [cm]", "yaw [deg]"});
  table_->setVerticalHeaderLabels({tr("mean"), tr("std. deviation")});
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->verticalHeader()->setDefaultSectionSize(24);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setFixedHeight(table_->horizontalHeader()->sizeHint().height() + 2 * 24 + 4);
  layout->addWidget(table_);
  caption_ = new QLabel;
  caption_->setObjectName("statsCaption");
  caption_->setWordWrap(true);
  layout->addWidget(caption_);

  layout->addWidget(new QLabel(tr("<b>Step response</b> (latest setpoint change)")));
  steps_ = new QTableWidget(4, 5);
  steps_->setObjectName("stepTable");
  steps_->setHorizontalHeaderLabels(
      {tr("step"), tr("at [s]"), tr("rise 10-90 % [s]"), tr("overshoot [%]"), tr("settling [s]")});
  steps_->setVerticalHeaderLabels({"X", "Y", "Z", "yaw"});
  steps_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  steps_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  steps_->verticalHeader()->setDefaultSectionSize(22);
  steps_->setMinimumHeight(steps_->horizontalHeader()->sizeHint().height() + 4 * 22 + 4);
  layout->addWidget(steps_, 1);
}

void StatsPanel::refresh(const TelemetryStore& store) {
  ErrorStatsOptions opt;
  opt.window_s = window_->value();
  opt.hovering_only = hovering_only_->isChecked();
  opt.prefer_truth = truth_->isChecked();
  stats_ = computeErrorStats(store, opt);
  for (int a = 0; a < 4; ++a) {
    if (stats_.samples == 0) {
      table_->setItem(0, a, cell("-"));
      table_->setItem(1, a, cell("-"));
    } else {
      table_->setItem(
          0, a,
          cell(QString::number(stats_.mean[static_cast<std::size_t>(a)] * kFactor[a], 'f', 2)));
      table_->setItem(
          1, a,
          cell(QString::number(stats_.stddev[static_cast<std::size_t>(a)] * kFactor[a], 'f', 2)));
    }
  }
  caption_->setText(
      stats_.samples == 0
          ? tr("no samples in the window%1").arg(opt.hovering_only ? tr(" while hovering") : "")
          : tr("%1 samples, %2 s to %3 s, |setpoint - %4|  (paper, Table 2: X 12.39/9.45, "
               "Y 10.27/6.64, Z 4.02/2.75 cm, yaw 4.87/3.96 deg)")
                .arg(stats_.samples)
                .arg(stats_.t0_s, 0, 'f', 1)
                .arg(stats_.t1_s, 0, 'f', 1)
                .arg(stats_.against_truth ? tr("truth") : tr("estimate")));

  StepResponseOptions so;
  so.prefer_truth = truth_->isChecked();
  for (int a = 0; a < 4; ++a) {
    const auto r = latestStepResponse(store, static_cast<ErrorAxis>(a), so);
    const double f = kFactor[a];
    const QString unit = a == 3 ? QString::fromUtf8("°") : QString(" cm");
    auto opt_text = [](const std::optional<double>& v, int prec, const QString& none) {
      return v ? QString::number(*v, 'f', prec) : none;
    };
    if (!r) {
      for (int c = 0; c < 5; ++c) steps_->setItem(a, c, cell("-"));
      continue;
    }
    steps_->setItem(
        a, 0,
        cell(
            QString("%1 -> %2%3").arg(r->from * f, 0, 'f', 1).arg(r->to * f, 0, 'f', 1).arg(unit)));
    steps_->setItem(a, 1, cell(QString::number(r->step_time_s, 'f', 1)));
    steps_->setItem(a, 2, cell(opt_text(r->rise_time_s, 2, tr("not reached"))));
    steps_->setItem(a, 3, cell(opt_text(r->overshoot_percent, 1, "-")));
    steps_->setItem(a, 4, cell(opt_text(r->settling_time_s, 2, tr("not settled"))));
  }
}

}  // namespace pingpose::gs::ui

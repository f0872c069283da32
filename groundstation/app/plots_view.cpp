#include "plots_view.hpp"

#include "plot_style.hpp"

#include <qcustomplot.h>

#include <QCheckBox>
#include <QComboBox>
#include <QFontMetrics>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QScrollBar>
#include <QTabWidget>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

namespace pingpose::gs::ui {

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

const QColor kEstimate(31, 119, 180);
const QColor kSetpoint(214, 39, 40);
const QColor kTruth(0, 0, 0);
const QColor kP(31, 119, 180), kI(44, 160, 44), kD(255, 127, 14), kOut(20, 20, 20);

}  // namespace

PlotsView::PlotsView(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  auto* controls = new QHBoxLayout;
  controls->addWidget(new QLabel(tr("Window:")));
  window_combo_ = new QComboBox;
  window_combo_->setObjectName("plotWindowCombo");
  for (const auto& w : kPlotWindows) window_combo_->addItem(tr(w.label), w.seconds);
  window_combo_->setCurrentIndex(1);
  controls->addWidget(window_combo_);
  pause_box_ = new QCheckBox(tr("Pause"));
  pause_box_->setObjectName("plotPauseBox");
  pause_box_->setToolTip(
      tr("Freeze the plots; scroll back with the bar below. Dragging or "
         "zooming a plot pauses too."));
  controls->addWidget(pause_box_);
  autoscale_button_ = new QPushButton(tr("Autoscale"));
  autoscale_button_->setObjectName("plotAutoscaleButton");
  autoscale_button_->setToolTip(tr("Fit the value axes to the data again after zooming"));
  controls->addWidget(autoscale_button_);
  auto* live_button = new QPushButton(tr("Live"));
  live_button->setObjectName("plotLiveButton");
  live_button->setToolTip(tr("Unpause, follow the newest data and autoscale"));
  controls->addWidget(live_button);
  range_label_ = new QLabel;
  range_label_->setObjectName("plotRangeLabel");
  controls->addWidget(range_label_, 1, Qt::AlignRight);
  layout->addLayout(controls);

  tabs_ = new QTabWidget;
  tabs_->setObjectName("plotTabs");
  layout->addWidget(tabs_, 1);
  scroll_ = new QScrollBar(Qt::Horizontal);
  scroll_->setObjectName("plotScrollBar");
  scroll_->setEnabled(false);
  layout->addWidget(scroll_);

  using S = Series;
  auto page = [this](const QString& title) {
    auto* w = new QWidget;
    auto* v = new QVBoxLayout(w);
    v->setContentsMargins(2, 2, 2, 2);
    v->setSpacing(2);
    tabs_->addTab(w, title);
    pages_.emplace_back();
    return std::pair{w, v};
  };
  // graphs: name, series, scale, colour, dashed, truth
  {
    auto [w, v] = page(tr("Position"));
    const char* names[] = {"x", "y", "z"};
    const S est[] = {S::kX, S::kY, S::kZ};
    const S sp[] = {S::kSetpointX, S::kSetpointY, S::kSetpointZ};
    const S tr_[] = {S::kTruthX, S::kTruthY, S::kTruthZ};
    for (int i = 0; i < 3; ++i) {
      Plot p = makePlot(w, QString("%1 [m]").arg(names[i]),
                        {{tr("estimate"), est[i], 1.0, kEstimate, false, false},
                         {tr("setpoint"), sp[i], 1.0, kSetpoint, true, false},
                         {tr("truth"), tr_[i], 1.0, kTruth, false, true}});
      v->addWidget(p.plot);
      pages_.back().push_back(p);
    }
  }
  {
    auto [w, v] = page(tr("Attitude"));
    Plot roll = makePlot(w, tr("roll [deg]"),
                         {{tr("estimate"), S::kRoll, kDeg, kEstimate, false, false},
                          {tr("command"), S::kCommandRoll, kDeg, kSetpoint, true, false},
                          {tr("truth"), S::kTruthRoll, kDeg, kTruth, false, true}});
    Plot pitch = makePlot(w, tr("pitch [deg]"),
                          {{tr("estimate"), S::kPitch, kDeg, kEstimate, false, false},
                           {tr("command"), S::kCommandPitch, kDeg, kSetpoint, true, false},
                           {tr("truth"), S::kTruthPitch, kDeg, kTruth, false, true}});
    // Unwrapped: at the default heading of 180 deg the wrapped yaw is a band between +-180.
    Plot yaw = makePlot(w, tr("yaw [deg]"),
                        {{tr("estimate"), S::kYawUnwrapped, kDeg, kEstimate, false, false},
                         {tr("setpoint"), S::kSetpointYawUnwrapped, kDeg, kSetpoint, true, false},
                         {tr("truth"), S::kTruthYawUnwrapped, kDeg, kTruth, false, true}});
    Plot conf =
        makePlot(w, tr("confidence"),
                 {{tr("confidence"), S::kConfidence, 1.0, QColor(148, 103, 189), false, false}});
    for (Plot* p : {&roll, &pitch, &yaw, &conf}) {
      v->addWidget(p->plot);
      pages_.back().push_back(*p);
    }
  }
  {
    auto [w, v] = page(tr("PID terms"));
    // Short titles: a rotated title longer than its plot is high is clipped.
    const char* names[] = {"roll [rad]", "pitch [rad]", "yaw [rad/s]", "thrust [N]"};
    for (int a = 0; a < protocol::kAxisCount; ++a) {
      const auto axis = static_cast<protocol::Axis>(a);
      Plot p = makePlot(w, tr(names[a]),
                        {{"P", pidSeries(axis, 0), 1.0, kP, false, false},
                         {"I", pidSeries(axis, 1), 1.0, kI, false, false},
                         {"D", pidSeries(axis, 2), 1.0, kD, false, false},
                         {tr("output"), pidSeries(axis, 3), 1.0, kOut, false, false}});
      v->addWidget(p.plot);
      pages_.back().push_back(p);
    }
  }

  // The plots of a page share their time range: only the bottom one has the time axis'
  // labels, which leaves the others room for their value axis' title. Each plot is at least
  // as high as its title is long.
  for (auto& page : pages_) {
    for (std::size_t i = 0; i < page.size(); ++i) {
      QCustomPlot* plot = page[i].plot;
      const bool bottom = i + 1 == page.size();
      if (!bottom) {
        plot->xAxis->setLabel(QString());
        plot->xAxis->setTickLabels(false);
      }
      const int title =
          QFontMetrics(plot->yAxis->labelFont()).horizontalAdvance(plot->yAxis->label());
      plot->setMinimumHeight(std::max(80, title + (bottom ? 44 : 10)));
    }
  }

  connect(window_combo_, &QComboBox::currentIndexChanged, this,
          [this](int i) { setWindowSeconds(window_combo_->itemData(i).toDouble()); });
  connect(pause_box_, &QCheckBox::toggled, this, [this](bool on) { setPaused(on); });
  connect(autoscale_button_, &QPushButton::clicked, this, [this] { setAutoscale(true); });
  connect(live_button, &QPushButton::clicked, this, [this] {
    setPaused(false);
    setAutoscale(true);
  });
  connect(tabs_, &QTabWidget::currentChanged, this, [this](int) { dirty_ = true; });
  connect(scroll_, &QScrollBar::valueChanged, this, [this](int value) {
    if (updating_) return;
    view_end_s_ = value / 10.0;
    dirty_ = true;
  });
}

PlotsView::Plot PlotsView::makePlot(
    QWidget* parent, const QString& y_label,
    const std::vector<std::tuple<QString, Series, double, QColor, bool, bool>>& graphs) {
  Plot p;
  p.plot = new QCustomPlot(parent);
  p.plot->setMinimumHeight(80);  // four plots and the controls fit a 720-pixel window
  stylePlot(p.plot);
  p.plot->xAxis->setLabel(tr("agent time [s]"));
  p.plot->yAxis->setLabel(y_label);
  p.plot->setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);
  for (const auto& [name, series, scale, colour, dashed, truth] : graphs) {
    QCPGraph* g = p.plot->addGraph();
    g->setName(name);
    // Thin cosmetic pens keep the raster engine on its fast line path, which a wide or
    // dashed stroke leaves (the cost: docs/groundstation.md, Plots).
    QPen pen(colour, 1.0);
    pen.setCosmetic(true);
    if (dashed) pen.setStyle(Qt::DashLine);
    if (truth) pen.setColor(QColor(colour.red(), colour.green(), colour.blue(), 170));
    g->setPen(pen);
    g->setAdaptiveSampling(true);
    p.traces.push_back({series, scale});
    p.truth.push_back(truth);
  }
  QCustomPlot* plot = p.plot;
  connect(plot->xAxis, qOverload<const QCPRange&>(&QCPAxis::rangeChanged), this,
          [this, plot](const QCPRange&) { onUserRange(plot); });
  connect(plot->yAxis, qOverload<const QCPRange&>(&QCPAxis::rangeChanged), this,
          [this](const QCPRange&) {
            if (!updating_) autoscale_ = false;
          });
  return p;
}

void PlotsView::onUserRange(QCustomPlot* source) {
  if (updating_) return;
  // A drag or zoom by the operator: freeze the view there, and make the other plots of the
  // page follow the same time range.
  const QCPRange r = source->xAxis->range();
  window_s_ = r.size();
  view_end_s_ = r.upper;
  if (!paused_) {
    paused_ = true;
    pause_box_->blockSignals(true);
    pause_box_->setChecked(true);
    pause_box_->blockSignals(false);
  }
  dirty_ = true;
}

void PlotsView::setWindowSeconds(double seconds) {
  window_s_ = seconds;
  for (int i = 0; i < window_combo_->count(); ++i) {
    if (window_combo_->itemData(i).toDouble() == seconds) {
      window_combo_->blockSignals(true);
      window_combo_->setCurrentIndex(i);
      window_combo_->blockSignals(false);
    }
  }
  dirty_ = true;
}

void PlotsView::setPaused(bool paused) {
  paused_ = paused;
  pause_box_->blockSignals(true);
  pause_box_->setChecked(paused);
  pause_box_->blockSignals(false);
  if (!paused) {
    // Back to the chosen window of the combo box.
    window_s_ = window_combo_->currentData().toDouble();
  }
  scroll_->setEnabled(paused);
  dirty_ = true;
}

void PlotsView::setAutoscale(bool on) {
  autoscale_ = on;
  dirty_ = true;
}

void PlotsView::showTab(int index) {
  tabs_->setCurrentIndex(index);
  dirty_ = true;
}

int PlotsView::visiblePlotCount() const {
  return static_cast<int>(pages_[static_cast<std::size_t>(tabs_->currentIndex())].size());
}

int PlotsView::pointCount(int plot, int graph) const {
  const auto& page = pages_[static_cast<std::size_t>(tabs_->currentIndex())];
  return page[static_cast<std::size_t>(plot)].plot->graph(graph)->dataCount();
}

void PlotsView::updateScrollBar(const TelemetryStore& store) {
  updating_ = true;
  if (store.empty()) {
    scroll_->setRange(0, 0);
  } else {
    scroll_->setRange(static_cast<int>(store.firstTime() * 10),
                      static_cast<int>(std::ceil(store.lastTime() * 10)));
    scroll_->setPageStep(std::max(1, static_cast<int>(window_s_ * 10)));
    scroll_->setValue(static_cast<int>(view_end_s_ * 10));
  }
  updating_ = false;
}

bool PlotsView::refresh(const TelemetryStore& store, bool force) {
  const int tab = tabs_->currentIndex();
  const bool data_changed = store.version() != drawn_version_;
  if (!force && !dirty_ && tab == drawn_tab_ && (!data_changed || paused_)) return false;
  drawn_version_ = store.version();
  drawn_tab_ = tab;
  dirty_ = false;

  double t1 = 0, t0 = 0;
  if (!store.empty()) {
    if (!paused_) view_end_s_ = store.lastTime();
    t1 = view_end_s_;
    t0 = window_s_ > 0 ? t1 - window_s_ : store.firstTime();
    if (window_s_ <= 0) t1 = std::max(t1, store.firstTime() + 1.0);
  } else {
    t1 = window_s_ > 0 ? window_s_ : 10;
  }
  updateScrollBar(store);
  range_label_->setText(store.empty() ? tr("no telemetry")
                                      : tr("%1 s to %2 s%3")
                                            .arg(t0, 0, 'f', 1)
                                            .arg(t1, 0, 'f', 1)
                                            .arg(paused_ ? tr("  (paused)") : QString()));

  updating_ = true;
  auto& page = pages_[static_cast<std::size_t>(tab)];
  QVector<QCPGraphData> data;
  for (auto& p : page) {
    // At most two points per pixel column: more cannot be seen.
    const std::size_t buckets =
        static_cast<std::size_t>(std::max(200, p.plot->axisRect()->width()));
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t g = 0; g < p.traces.size(); ++g) {
      QCPGraph* graph = p.plot->graph(static_cast<int>(g));
      const bool show = !p.truth[g] || store.hasTruth();
      graph->setVisible(show);
      // A legend entry for an absent truth trace would only confuse.
      if (show)
        graph->addToLegend();
      else
        graph->removeFromLegend();
      if (!show || store.empty()) {
        graph->data()->clear();
        continue;
      }
      store.decimate(p.traces[g].series, t0, t1, buckets, t_, v_);
      data.resize(static_cast<int>(t_.size()));
      const double scale = p.traces[g].scale;
      for (std::size_t i = 0; i < t_.size(); ++i) {
        const double v = v_[i] * scale;
        data[static_cast<int>(i)] = QCPGraphData(t_[i], v);
        if (std::isfinite(v)) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      }
      graph->data()->set(data, true);
    }
    p.plot->xAxis->setRange(t0, t1);
    if (autoscale_ && lo <= hi) {
      const double span = std::max(hi - lo, 1e-3);
      p.plot->yAxis->setRange(lo - 0.08 * span, hi + 0.12 * span);
    }
    p.plot->replot(QCustomPlot::rpQueuedReplot);
  }
  updating_ = false;
  return true;
}

void PlotsView::setMarkers(const std::vector<std::pair<double, QString>>& marks) {
  for (auto& [plot, item] : mark_items_) plot->removeItem(item);
  mark_items_.clear();
  marks_ = marks;
  const QColor colour(148, 52, 170);
  for (auto& page : pages_)
    for (auto& p : page)
      for (const auto& [t, text] : marks_) {
        auto* line = new QCPItemStraightLine(p.plot);
        line->point1->setCoords(t, 0);
        line->point2->setCoords(t, 1);
        line->setPen(QPen(colour, 1, Qt::DashDotLine));
        auto* label = new QCPItemText(p.plot);
        label->position->setTypeX(QCPItemPosition::ptPlotCoords);
        label->position->setTypeY(QCPItemPosition::ptAxisRectRatio);
        label->position->setCoords(t, 0.0);
        label->setPositionAlignment(Qt::AlignLeft | Qt::AlignTop);
        label->setColor(colour);
        QFont f = p.plot->font();
        f.setPointSize(7);
        label->setFont(f);
        label->setText(text);
        label->setClipToAxisRect(true);
        mark_items_.emplace_back(p.plot, line);
        mark_items_.emplace_back(p.plot, label);
      }
  dirty_ = true;
}

void PlotsView::replotNow() {
  for (auto& p : pages_[static_cast<std::size_t>(tabs_->currentIndex())])
    p.plot->replot(QCustomPlot::rpImmediateRefresh);
}

}  // namespace pingpose::gs::ui

#include "trajectory_view.hpp"

#include <qcustomplot.h>

#include <QHBoxLayout>
#include <algorithm>
#include <cmath>

namespace pingpose::gs::ui {

namespace {
constexpr int kTrailSegments = 6;
const QColor kTrail(31, 119, 180);
}  // namespace

TrajectoryView::TrajectoryView(QWidget* parent) : QWidget(parent) {
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(2);
  top_ = makeView(tr("top view (x-y)"), 1);
  side_ = makeView(tr("side view (x-z)"), 2);
  layout->addWidget(top_.plot);
  layout->addWidget(side_.plot);
  setRig(rig_);
}

TrajectoryView::View TrajectoryView::makeView(const QString& title, int axis_b) {
  View v;
  v.axis_b = axis_b;
  v.plot = new QCustomPlot(this);
  v.plot->setMinimumSize(200, 170);
  QFont small = v.plot->font();
  small.setPointSize(9);
  v.plot->plotLayout()->insertRow(0);
  auto* t = new QCPTextElement(v.plot, title, small);
  v.plot->plotLayout()->addElement(0, 0, t);
  v.plot->xAxis->setLabel("x [m]");
  v.plot->yAxis->setLabel(axis_b == 1 ? "y [m]" : "z [m]");
  for (QCPAxis* a : {v.plot->xAxis, v.plot->yAxis}) {
    a->setLabelFont(small);
    a->setTickLabelFont(small);
  }
  // Top view: looking down with +X right and +Y up the page. Side view: +Z up.
  for (int i = 0; i < kTrailSegments; ++i) {
    auto* c = new QCPCurve(v.plot->xAxis, v.plot->yAxis);
    const int alpha = 40 + (215 * (i + 1)) / kTrailSegments;
    c->setPen(QPen(QColor(kTrail.red(), kTrail.green(), kTrail.blue(), alpha), 1.2 + 0.25 * i));
    v.trail.push_back(c);
  }
  v.pattern = v.plot->addGraph();
  v.pattern->setLineStyle(QCPGraph::lsNone);
  v.pattern->setScatterStyle(
      QCPScatterStyle(QCPScatterStyle::ssDisc, QColor(255, 140, 0), QColor(255, 140, 0), 9));
  v.pattern->setName(tr("pattern"));
  v.setpoint = v.plot->addGraph();
  v.setpoint->setLineStyle(QCPGraph::lsNone);
  v.setpoint->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssCrossCircle,
                                              QPen(QColor(214, 39, 40), 2), Qt::NoBrush, 14));
  v.vehicle = v.plot->addGraph();
  v.vehicle->setLineStyle(QCPGraph::lsNone);
  v.vehicle->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssCircle, QPen(QColor(20, 20, 20), 2),
                                             QColor(31, 119, 180), 10));
  v.heading = new QCPCurve(v.plot->xAxis, v.plot->yAxis);
  v.heading->setPen(QPen(QColor(20, 20, 20), 2));
  v.plot->setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);
  return v;
}

void TrajectoryView::setRig(const RigModel& rig) {
  rig_ = rig;
  const auto world = rig_.markersWorld();
  for (View* v : {&top_, &side_}) {
    QVector<double> a, b;
    for (const auto& m : world) {
      a.push_back(m.x());
      b.push_back(m[v->axis_b]);
    }
    v->pattern->setData(a, b);
  }
  drawn_version_ = ~std::uint64_t{0};
}

int TrajectoryView::trailPoints() const {
  int n = 0;
  for (auto* c : top_.trail) n += c->dataCount();
  return n;
}

void TrajectoryView::fitAspect(View& v) {
  // Show the pattern, the trail and the setpoint with equal metres per pixel on both axes.
  double xmin = -0.2, xmax = 2.2;
  double bmin = v.axis_b == 1 ? -1.0 : 0.0, bmax = v.axis_b == 1 ? 1.0 : 1.6;
  auto grow = [&](double x, double b) {
    if (!std::isfinite(x) || !std::isfinite(b)) return;
    xmin = std::min(xmin, x - 0.2);
    xmax = std::max(xmax, x + 0.2);
    bmin = std::min(bmin, b - 0.2);
    bmax = std::max(bmax, b + 0.2);
  };
  for (auto* c : v.trail)
    for (auto it = c->data()->constBegin(); it != c->data()->constEnd(); ++it)
      grow(it->key, it->value);
  for (QCPGraph* g : {v.setpoint, v.vehicle, v.pattern})
    for (auto it = g->data()->constBegin(); it != g->data()->constEnd(); ++it)
      grow(it->key, it->value);
  const double w = std::max(1, v.plot->axisRect()->width());
  const double h = std::max(1, v.plot->axisRect()->height());
  const double per_px = std::max((xmax - xmin) / w, (bmax - bmin) / h);
  const double xc = (xmin + xmax) / 2, bc = (bmin + bmax) / 2;
  v.plot->xAxis->setRange(xc - per_px * w / 2, xc + per_px * w / 2);
  v.plot->yAxis->setRange(bc - per_px * h / 2, bc + per_px * h / 2);
}

bool TrajectoryView::refresh(const TelemetryStore& store, bool force) {
  if (!force && store.version() == drawn_version_) return false;
  drawn_version_ = store.version();
  for (View* v : {&top_, &side_}) {
    for (auto* c : v->trail) c->data()->clear();
    v->setpoint->data()->clear();
    v->vehicle->data()->clear();
    v->heading->data()->clear();
  }
  if (!store.empty()) {
    const std::size_t begin = store.lowerBound(store.lastTime() - trail_s_);
    const std::size_t n = store.size() - begin;
    const std::size_t step = std::max<std::size_t>(1, n / 900);
    const double t_now = store.lastTime();
    int last_seg = -1;
    for (std::size_t i = begin; i < store.size(); i += step) {
      const double age = t_now - store.time(i);
      const int seg =
          std::clamp(kTrailSegments - 1 - static_cast<int>(age / trail_s_ * kTrailSegments), 0,
                     kTrailSegments - 1);
      const double x = store.value(Series::kX, i), y = store.value(Series::kY, i),
                   z = store.value(Series::kZ, i);
      if (!std::isfinite(x)) continue;
      // Segments share their end points so the trail has no breaks.
      if (last_seg >= 0 && last_seg != seg) {
        top_.trail[static_cast<std::size_t>(last_seg)]->addData(static_cast<double>(i), x, y);
        side_.trail[static_cast<std::size_t>(last_seg)]->addData(static_cast<double>(i), x, z);
      }
      last_seg = seg;
      top_.trail[static_cast<std::size_t>(seg)]->addData(static_cast<double>(i), x, y);
      side_.trail[static_cast<std::size_t>(seg)]->addData(static_cast<double>(i), x, z);
    }
    const auto& s = store.latest();
    if (s) {
      top_.setpoint->addData(s->setpoint_position_m[0], s->setpoint_position_m[1]);
      side_.setpoint->addData(s->setpoint_position_m[0], s->setpoint_position_m[2]);
      if (s->pose_valid) {
        top_.vehicle->addData(s->position_m[0], s->position_m[1]);
        side_.vehicle->addData(s->position_m[0], s->position_m[2]);
        const double yaw = s->rpy_rad[2];
        top_.heading->addData(0, s->position_m[0], s->position_m[1]);
        top_.heading->addData(1, s->position_m[0] + 0.25 * std::cos(yaw),
                              s->position_m[1] + 0.25 * std::sin(yaw));
      }
    }
  }
  for (View* v : {&top_, &side_}) {
    fitAspect(*v);
    v->plot->replot(QCustomPlot::rpQueuedReplot);
  }
  return true;
}

}  // namespace pingpose::gs::ui

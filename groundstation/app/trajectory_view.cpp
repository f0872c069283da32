#include "trajectory_view.hpp"

#include <qcustomplot.h>

#include <QHBoxLayout>
#include <QLabel>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "pingpose/common/transforms.hpp"
#include "pingpose/gs/scene.hpp"

namespace pingpose::gs::ui {

namespace {
constexpr int kTrailSegments = 6;
const QColor kTrail(31, 119, 180);
const QColor kTarget(148, 52, 170);
const QColor kRefused(200, 20, 20);
const QColor kFov(110, 90, 200);

// Degrees in (-180, 180], as the editor shows a heading towards the pattern: 180, not -180.
double yawDegrees(double yaw_rad) {
  const double d = wrapAngle(yaw_rad) * 180.0 / kPi;
  return d <= -179.5 ? d + 360.0 : d;
}
}  // namespace

TrajectoryView::TrajectoryView(QWidget* parent) : QWidget(parent) {
  auto* outer = new QVBoxLayout(this);
  outer->setContentsMargins(0, 0, 0, 0);
  outer->setSpacing(1);
  auto* layout = new QHBoxLayout;
  layout->setSpacing(2);
  top_ = makeView(tr("top view (x-y)"), 1);
  side_ = makeView(tr("side view (x-z)"), 2);
  layout->addWidget(top_.plot);
  layout->addWidget(side_.plot);
  outer->addLayout(layout, 1);
  // docs/frames.md in one line: what W is, what yaw 180 deg means, the units.
  legend_ = new QLabel(
      tr("<small><b>World W</b>: origin on the floor below the pattern, <b>+X</b> from the "
         "pattern into the room, <b>+Z</b> up, <b>+Y</b> = Z&times;X. <b>Yaw</b>: heading of "
         "body x from +X; <b>180&deg;</b> faces the pattern. m, deg. "
         "<span style='color:#6e5ac8'>Violet</span>: camera view to the estimator's "
         "range.</small>"));
  legend_->setObjectName("sceneLegend");
  legend_->setWordWrap(true);
  outer->addWidget(legend_);
  attitude_ = new QCPItemText(side_.plot);
  attitude_->position->setType(QCPItemPosition::ptAxisRectRatio);
  attitude_->position->setCoords(0.98, 0.02);
  attitude_->setPositionAlignment(Qt::AlignRight | Qt::AlignTop);
  QFont att = side_.plot->font();
  att.setPointSize(8);
  attitude_->setFont(att);
  attitude_->setBrush(QBrush(QColor(255, 255, 255, 200)));
  attitude_->setPadding(QMargins(3, 1, 3, 1));
  attitude_->setText({});
  warning_ = new QCPItemText(top_.plot);
  warning_->position->setType(QCPItemPosition::ptAxisRectRatio);
  warning_->position->setCoords(0.02, 0.02);
  warning_->setPositionAlignment(Qt::AlignLeft | Qt::AlignTop);
  QFont bold = top_.plot->font();
  bold.setPointSize(9);
  bold.setBold(true);
  warning_->setFont(bold);
  warning_->setColor(Qt::white);
  warning_->setBrush(QBrush(kRefused));
  warning_->setPadding(QMargins(4, 2, 4, 2));
  warning_->setText(tr("target out of view"));
  warning_->setVisible(false);
  setRig(rig_);
}

int TrajectoryView::fovPoints(bool top) const {
  return (top ? top_ : side_).fov->dataCount();
}

QString TrajectoryView::attitudeText() const {
  return attitude_->text();
}

QString TrajectoryView::legendText() const {
  return legend_->text();
}

QString TrajectoryView::title(bool top) const {
  return (top ? top_ : side_).title->text();
}

bool TrajectoryView::targetShown() const {
  return top_.target->dataCount() > 0;
}

void TrajectoryView::setEnvelope(const std::optional<EnvelopeModel>& model) {
  model_ = model;
  envelope_.reset();
  if (model_) envelope_.emplace(model_->envelope());
  for (View* v : {&top_, &side_}) {
    v->grid.reset();
    v->shade->setVisible(false);
    v->title->setText(v->base_title);
  }
  drawn_version_ = ~std::uint64_t{0};
}

void TrajectoryView::setTarget(const std::optional<SetpointPose>& target, bool refused) {
  const bool same = target_.has_value() == target.has_value() && refused == target_refused_ &&
                    (!target || (target_->position_m == target->position_m &&
                                 target_->yaw_rad == target->yaw_rad));
  if (same) return;
  target_ = target;
  target_refused_ = refused && target.has_value();
  drawn_version_ = ~std::uint64_t{0};
}

void TrajectoryView::drawGrid(View& v) {
  QCPColorMapData* d = v.shade->data();
  if (!v.grid || v.grid->margin_px.empty()) {
    v.shade->setVisible(false);
    v.title->setText(v.base_title);
    return;
  }
  const VisibilityGrid& g = *v.grid;
  d->setSize(g.a.count, g.b.count);
  d->setRange(QCPRange(g.a.min, g.a.max), QCPRange(g.b.min, g.b.max));
  const double need = model_->config.margin_px;
  for (int j = 0; j < g.b.count; ++j)
    for (int i = 0; i < g.a.count; ++i) {
      const float m = g.margin_px[static_cast<std::size_t>(j) * g.a.count + i];
      d->setCell(i, j, m >= need ? 2.0 : (m >= 0 ? 1.0 : 0.0));
    }
  v.shade->setDataRange(QCPRange(0, 2));
  v.shade->setVisible(true);
  const double fixed = std::abs(g.fixed) < 0.005 ? 0.0 : g.fixed;  // no "-0.00"
  const QString where =
      v.axis_b == 1 ? tr("z %1 m").arg(fixed, 0, 'f', 2) : tr("y %1 m").arg(fixed, 0, 'f', 2);
  // Second line: the slice shaded, at the set-point (green: in view with the margin).
  QString text = g.facing ? tr("%1\nin view at %2, facing the pattern").arg(v.base_title, where)
                          : tr("%1\nin view at %2, yaw %3°")
                                .arg(v.base_title, where)
                                .arg(yawDegrees(g.yaw_rad), 0, 'f', 0);
  if (!model_->enabled) text += tr(" (check off)");
  v.title->setText(text);
}

void TrajectoryView::updateShading(const protocol::StateMessage* latest, bool force) {
  if (!envelope_ || !latest) return;
  const SetpointPose sp = setpointOf(*latest);
  if (!sp.position_m.allFinite() || !std::isfinite(sp.yaw_rad)) return;
  constexpr double kMoved_m = 0.005, kTurned_rad = 0.2 * kPi / 180.0;
  auto stale = [&](const View& v, double fixed) {
    return !v.grid || std::abs(v.grid->fixed - fixed) > kMoved_m ||
           (!v.grid->facing && std::abs(wrapAngle(v.grid->yaw_rad - sp.yaw_rad)) > kTurned_rad);
  };
  const bool top = stale(top_, sp.position_m.z()), side = stale(side_, sp.position_m.y());
  if (!top && !side) return;
  // While the set-point slews, at most five times a second (each grid is a few ms).
  shading_pending_ = !force && shaded_at_.isValid() && shaded_at_.elapsed() < 200;
  if (shading_pending_) return;
  shaded_at_.restart();
  if (top) {
    top_.grid = topViewGrid(*model_, *envelope_, sp);
    drawGrid(top_);
  }
  if (side) {
    side_.grid = sideViewGrid(*model_, *envelope_, sp);
    drawGrid(side_);
  }
}

void TrajectoryView::drawTarget(const protocol::StateMessage* latest) {
  for (View* v : {&top_, &side_}) {
    v->target->data()->clear();
    v->target_line->data()->clear();
  }
  warning_->setVisible(false);
  if (!target_) return;
  const QColor c = target_refused_ ? kRefused : kTarget;
  for (View* v : {&top_, &side_}) {
    const double b = target_->position_m[v->axis_b];
    v->target->addData(target_->position_m.x(), b);
    v->target->setScatterStyle(
        QCPScatterStyle(QCPScatterStyle::ssStar, QPen(c, 2.5), Qt::NoBrush, 16));
    if (latest) {
      QPen dashed(c, 1.5, Qt::DashLine);
      v->target_line->setPen(dashed);
      v->target_line->addData(0, latest->setpoint_position_m[0],
                              latest->setpoint_position_m[static_cast<std::size_t>(v->axis_b)]);
      v->target_line->addData(1, target_->position_m.x(), b);
    }
  }
  if (target_->position_m.allFinite()) {
    top_.target->setName(tr("target"));
    // The target's heading, as the vehicle's.
    top_.target_line->addData(2, target_->position_m.x(), target_->position_m.y());
    top_.target_line->addData(3, target_->position_m.x() + 0.2 * std::cos(target_->yaw_rad),
                              target_->position_m.y() + 0.2 * std::sin(target_->yaw_rad));
  }
  warning_->setVisible(target_refused_);
}

TrajectoryView::View TrajectoryView::makeView(const QString& title, int axis_b) {
  View v;
  v.axis_b = axis_b;
  v.plot = new QCustomPlot(this);
  v.plot->setMinimumSize(200, 170);
  QFont small = v.plot->font();
  small.setPointSize(9);
  v.plot->plotLayout()->insertRow(0);
  v.title = new QCPTextElement(v.plot, title, small);
  v.base_title = title;
  v.plot->plotLayout()->addElement(0, 0, v.title);
  v.plot->xAxis->setLabel("x [m]");
  v.plot->yAxis->setLabel(axis_b == 1 ? "y [m]" : "z [m]");
  for (QCPAxis* a : {v.plot->xAxis, v.plot->yAxis}) {
    a->setLabelFont(small);
    a->setTickLabelFont(small);
  }
  // The visible region first, so that everything else is drawn over it: transparent where
  // the pattern is out of view, amber where a ball is nearer the image edge than the
  // envelope's margin, green where the agent would accept a set-point.
  v.shade = new QCPColorMap(v.plot->xAxis, v.plot->yAxis);
  QCPColorGradient gradient;
  gradient.clearColorStops();
  gradient.setColorStopAt(0.0, QColor(255, 255, 255, 0));
  gradient.setColorStopAt(0.5, QColor(240, 170, 40, 45));
  gradient.setColorStopAt(1.0, QColor(60, 170, 80, 60));
  gradient.setLevelCount(3);
  v.shade->setGradient(gradient);
  v.shade->setInterpolate(false);
  v.shade->setTightBoundary(false);
  v.shade->setVisible(false);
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
  v.fov = new QCPCurve(v.plot->xAxis, v.plot->yAxis);
  v.fov->setPen(QPen(kFov, 1.2, Qt::DashLine));
  v.fov->setBrush(QColor(kFov.red(), kFov.green(), kFov.blue(), 25));
  v.arms = new QCPCurve(v.plot->xAxis, v.plot->yAxis);
  v.arms->setPen(QPen(QColor(20, 20, 20), 2.5));
  v.heading = new QCPCurve(v.plot->xAxis, v.plot->yAxis);
  v.heading->setPen(QPen(QColor(20, 20, 20), 2));
  v.target_line = new QCPCurve(v.plot->xAxis, v.plot->yAxis);
  v.target = v.plot->addGraph();
  v.target->setLineStyle(QCPGraph::lsNone);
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
  for (QCPGraph* g : {v.setpoint, v.vehicle, v.pattern, v.target})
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
  const protocol::StateMessage* latest = store.latest() ? &*store.latest() : nullptr;
  const bool stale = drawn_version_ == ~std::uint64_t{0};
  if (!force && !stale && !shading_pending_ && store.version() == drawn_version_) return false;
  drawn_version_ = store.version();
  updateShading(latest, force || stale);
  drawTarget(latest);
  for (View* v : {&top_, &side_}) {
    for (auto* c : v->trail) c->data()->clear();
    v->setpoint->data()->clear();
    v->vehicle->data()->clear();
    v->heading->data()->clear();
    v->fov->data()->clear();
    v->arms->data()->clear();
  }
  attitude_->setText({});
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
        // Attitude: the rotor arms as the vehicle is tilted; the camera's view out to the
        // estimator's range (flight.envelope.max_distance_m).
        const SceneVehicle sv =
            sceneVehicle(rig_, {s->position_m[0], s->position_m[1], s->position_m[2]},
                         s->rpy_rad[0], s->rpy_rad[1], s->rpy_rad[2]);
        const double range = model_ ? model_->config.max_distance_m : 2.5;
        for (View* v : {&top_, &side_}) {
          const auto b = static_cast<std::size_t>(v->axis_b);
          for (int k : {0, 2, 1, 3}) {
            const Eigen::Vector3d& p = sv.arm_ends_m[static_cast<std::size_t>(k)];
            v->arms->addData(v->arms->dataCount(), p.x(), p[b]);
            if (k == 2) v->arms->addData(v->arms->dataCount(), qQNaN(), qQNaN());
          }
          const auto& edges = fovEdgesIn(sv, v->axis_b);
          const Eigen::Vector3d a = sv.camera_m + range * edges[0];
          const Eigen::Vector3d c = sv.camera_m + range * edges[1];
          v->fov->addData(0, a.x(), a[b]);
          v->fov->addData(1, sv.camera_m.x(), sv.camera_m[b]);
          v->fov->addData(2, c.x(), c[b]);
        }
        attitude_->setText(tr("roll %1°  pitch %2°  yaw %3°")
                               .arg(s->rpy_rad[0] * 180 / kPi, 0, 'f', 1)
                               .arg(s->rpy_rad[1] * 180 / kPi, 0, 'f', 1)
                               .arg(yawDegrees(yaw), 0, 'f', 0));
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

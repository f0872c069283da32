#pragma once
// Top (x-y) and side (x-z) views of the flight in the world frame W: the pattern's balls,
// the setpoint, the vehicle (with its heading in the top view) and its trail, fading with
// age; shaded, the region where the pattern stays in view (the visibility envelope) at the
// set-point's height (top) or lateral y (side) and its yaw; a target typed into the
// set-point editor, red when the envelope would refuse it; the vehicle's attitude (its rotor
// arms, and roll, pitch, yaw in degrees) and the camera's field of view out to the
// estimator's range; under the views, a legend of the world frame and its units.
#include <QElapsedTimer>
#include <QWidget>
#include <optional>
#include <vector>

#include "pingpose/gs/reprojection.hpp"
#include "pingpose/gs/telemetry_store.hpp"
#include "pingpose/gs/visibility.hpp"

class QCustomPlot;
class QLabel;
class QCPColorMap;
class QCPCurve;
class QCPGraph;
class QCPItemText;
class QCPTextElement;

namespace pingpose::gs::ui {

class TrajectoryView : public QWidget {
  Q_OBJECT
 public:
  explicit TrajectoryView(QWidget* parent = nullptr);
  void setRig(const RigModel& rig);
  // Redraws from the store when it changed; the trail covers the last trail_s seconds.
  bool refresh(const TelemetryStore& store, bool force = false);
  void setTrailSeconds(double s) { trail_s_ = s; }
  int trailPoints() const;
  // The visibility envelope from the agent's configuration (nullopt: none, nothing shaded).
  void setEnvelope(const std::optional<EnvelopeModel>& model);
  // The editor's target (nullopt: none); refused: the envelope would refuse the move.
  void setTarget(const std::optional<SetpointPose>& target, bool refused);

  // For tests: the shaded grids (nullptr before the first set-point with an envelope), the
  // views' titles, and whether the target is drawn (and as refused).
  const VisibilityGrid* topGrid() const { return top_.grid ? &*top_.grid : nullptr; }
  const VisibilityGrid* sideGrid() const { return side_.grid ? &*side_.grid : nullptr; }
  QString title(bool top) const;
  bool targetShown() const;
  bool targetRefused() const { return target_refused_; }
  // The field of view drawn in a view (3 points: edge, camera, edge; 0 without a pose), the
  // attitude readout and the legend.
  int fovPoints(bool top) const;
  QString attitudeText() const;
  QString legendText() const;

 private:
  struct View {
    QCustomPlot* plot = nullptr;
    QCPTextElement* title = nullptr;
    QString base_title;
    QCPColorMap* shade = nullptr;
    QCPGraph* target = nullptr;
    QCPCurve* target_line = nullptr;
    std::optional<VisibilityGrid> grid;
    std::vector<QCPCurve*> trail;  // oldest segment first, more transparent
    QCPGraph* pattern = nullptr;
    QCPGraph* setpoint = nullptr;
    QCPGraph* vehicle = nullptr;
    QCPCurve* heading = nullptr;
    QCPCurve* fov = nullptr;   // edge ray, camera, edge ray
    QCPCurve* arms = nullptr;  // front-back and left-right arms
    int axis_b = 1;            // W axis on the plot's vertical: 1 (y) or 2 (z)
  };
  View makeView(const QString& title, int axis_b);
  void fitAspect(View& v);
  // Recomputes the shading when the set-point moved (at most every 0.2 s while it moves).
  void updateShading(const protocol::StateMessage* latest, bool force);
  void drawGrid(View& v);
  void drawTarget(const protocol::StateMessage* latest);

  View top_, side_;
  std::optional<EnvelopeModel> model_;
  std::optional<VisibilityEnvelope> envelope_;
  std::optional<SetpointPose> target_;
  bool target_refused_ = false;
  QCPItemText* warning_ = nullptr;
  QCPItemText* attitude_ = nullptr;
  QLabel* legend_ = nullptr;
  QElapsedTimer shaded_at_;
  bool shading_pending_ = false;  // the set-point moved but the shading waits its turn
  RigModel rig_;
  double trail_s_ = 30;
  std::uint64_t drawn_version_ = ~std::uint64_t{0};
  std::vector<double> t_, x_, y_, z_;
};

}  // namespace pingpose::gs::ui

#pragma once
// Top (x-y) and side (x-z) views of the flight in the world frame W: the pattern's balls,
// the setpoint, the vehicle (with its heading in the top view) and its trail, fading with
// age.
#include <QWidget>
#include <vector>

#include "pingpose/gs/reprojection.hpp"
#include "pingpose/gs/telemetry_store.hpp"

class QCustomPlot;
class QCPCurve;
class QCPGraph;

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

 private:
  struct View {
    QCustomPlot* plot = nullptr;
    std::vector<QCPCurve*> trail;  // oldest segment first, more transparent
    QCPGraph* pattern = nullptr;
    QCPGraph* setpoint = nullptr;
    QCPGraph* vehicle = nullptr;
    QCPCurve* heading = nullptr;
    int axis_b = 1;  // W axis on the plot's vertical: 1 (y) or 2 (z)
  };
  View makeView(const QString& title, int axis_b);
  void fitAspect(View& v);

  View top_, side_;
  RigModel rig_;
  double trail_s_ = 30;
  std::uint64_t drawn_version_ = ~std::uint64_t{0};
  std::vector<double> t_, x_, y_, z_;
};

}  // namespace pingpose::gs::ui

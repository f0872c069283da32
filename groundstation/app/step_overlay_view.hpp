#pragma once
// Before/after overlay of two step responses of one axis around the newest gain change
// (gs::StepOverlay): grey the last step with the old gains, coloured the latest with the new
// ones, each normalised to its step, with their rise time, overshoot and settling time.
#include <QWidget>

#include "pingpose/gs/session.hpp"
#include "pingpose/gs/step_overlay.hpp"

class QComboBox;
class QCustomPlot;
class QLabel;

namespace pingpose::gs::ui {

class StepOverlayView : public QWidget {
  Q_OBJECT
 public:
  explicit StepOverlayView(QWidget* parent = nullptr);
  // Redraws when a trace changed. Returns true when it did.
  bool refresh(const GroundSession& session);
  const StepOverlay& overlay() const { return overlay_; }
  int pointCount(int graph) const;  // 0: before, 1: after
  QString summary() const;

 private:
  StepOverlay overlay_;
  QComboBox* axis_ = nullptr;
  QCustomPlot* plot_ = nullptr;
  QLabel* summary_ = nullptr;
  bool dirty_ = true;
};

}  // namespace pingpose::gs::ui

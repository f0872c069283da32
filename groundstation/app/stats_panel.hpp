#pragma once
// The paper's Table 2 over a chosen window (mean and standard deviation of |error| in x, y,
// z [cm] and yaw [deg]) and the step response after the latest setpoint change.
#include <QWidget>

#include "pingpose/gs/statistics.hpp"

class QTableWidget;
class QDoubleSpinBox;
class QCheckBox;
class QLabel;

namespace pingpose::gs::ui {

class StatsPanel : public QWidget {
  Q_OBJECT
 public:
  explicit StatsPanel(QWidget* parent = nullptr);
  void refresh(const TelemetryStore& store);
  const ErrorStats& lastStats() const { return stats_; }

 private:
  QDoubleSpinBox* window_ = nullptr;
  QCheckBox* hovering_only_ = nullptr;
  QCheckBox* truth_ = nullptr;
  QTableWidget* table_ = nullptr;
  QTableWidget* steps_ = nullptr;
  QLabel* caption_ = nullptr;
  ErrorStats stats_;
};

}  // namespace pingpose::gs::ui

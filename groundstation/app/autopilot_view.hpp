#pragma once
// The vehicle's autopilot (a MAVLink vehicle: PX4, ArduPilot) as a compact panel: a
// headline and one row per value, coloured by level, from the Qt-free gs::autopilotPanel.
#include <QWidget>
#include <map>
#include <string>

#include "pingpose/gs/autopilot_panel.hpp"
#include "pingpose/gs/session.hpp"

class QGridLayout;
class QLabel;

namespace pingpose::gs::ui {

// The text colour of a level on the window's light background; the headline's background.
QString panelLevelColour(PanelLevel level);
QString panelLevelBackground(PanelLevel level);

class AutopilotView : public QWidget {
  Q_OBJECT
 public:
  explicit AutopilotView(QWidget* parent = nullptr);
  // Shows the session's latest status (cheap when nothing changed: only a new status, or
  // one turning stale, rebuilds the texts).
  void refresh(const GroundSession& session);
  const AutopilotPanel& panel() const { return panel_; }
  // The value label of a row (object name "autopilot_KEY"), nullptr if there is none.
  QLabel* valueLabel(const std::string& key) const;

 private:
  void display(const AutopilotPanel& panel);

  QLabel* headline_ = nullptr;
  QLabel* empty_ = nullptr;
  QGridLayout* grid_ = nullptr;
  std::map<std::string, std::pair<QLabel*, QLabel*>> rows_;  // key -> (label, value)
  AutopilotPanel panel_;
  std::uint64_t version_seen_ = ~std::uint64_t{0};
  bool stale_seen_ = false;
};

}  // namespace pingpose::gs::ui

#pragma once
// Gains of the four loops: kp, ki, kd and limits per axis; apply (one acked set_gains per
// axis), revert to the last values the agent accepted, +-percentage steps, and presets as
// YAML files (the agent's --config layout). Fields that differ from what the agent has
// (edited, not applied) are marked; new values from the agent never overwrite them.
#include <QWidget>
#include <map>

#include "commands_panel.hpp"
#include "pingpose/gs/gains.hpp"

class QDoubleSpinBox;
class QLabel;
class QComboBox;

namespace pingpose::gs::ui {

// Asks before large gain steps (largeGainChanges / ParameterModel::largeGainEdits); true
// when there are none or the operator confirms. No confirm function: never confirmed.
bool confirmLargeGainSteps(ConfirmFn* confirm, const std::vector<std::string>& steps);

class GainsPanel : public QWidget {
  Q_OBJECT
 public:
  // confirm (may be null: no question) is asked before a large change is sent.
  GainsPanel(SendFn send, ConfirmFn* confirm = nullptr, QWidget* parent = nullptr);
  // The agent's bound on kp, ki and kd (link.gain_max): larger values are errors here.
  void setGainMax(double gain_max);
  // Takes the agent's gains (from its configuration) as the applied values and into the
  // editor, except fields the operator edited and has not applied: those keep the edit and
  // stay marked. reason says why they came (e.g. "configuration version 3 -> 4").
  void setAgentGains(const GainSet& gains, const QString& reason = {});
  bool hasAgentGains() const { return have_applied_; }
  GainSet editorGains() const;
  void setEditorGains(const GainSet& gains);
  const GainSet& appliedGains() const { return applied_; }
  // Sends set_gains for one axis / every axis; false when not connected, invalid (the
  // reason shows in the axis's status label and the field is red) or a large change
  // (largeGainChanges: more than x2 or below /2) the operator did not confirm.
  bool applyAxis(protocol::Axis axis);
  void applyAll();
  void revert();
  // percent > 0 raises kp, ki, kd of the axis chosen in the combo box (or all).
  void step(double percent);
  // Empty on success, else the error (also shown in the panel).
  std::optional<std::string> savePreset(const QString& path);
  std::optional<std::string> loadPreset(const QString& path);
  void refresh(const GroundSession& session);
  // Fields edited and not applied (editor value != the agent's), marked in the panel.
  bool isMarked(protocol::Axis axis, int field) const;
  // The field's range error ("kp: must be >= 0, not -5"), shown red; empty when valid.
  QString fieldError(protocol::Axis axis, int field) const;
  int markedCount() const;

 signals:
  void fetchRequested();

 private:
  void showMessage(const QString& text, bool error);
  void updateMark(int axis, int field);
  // The value as the field shows it (rounded to its decimals).
  double shown(int axis, int field, double v) const;

  SendFn send_;
  ConfirmFn* confirm_ = nullptr;
  double gain_max_ = 1000;  // PROTOCOL.md 4.4's default until the agent's arrives
  QDoubleSpinBox* fields_[protocol::kAxisCount][6] = {};
  QLabel* status_[protocol::kAxisCount] = {};
  QComboBox* step_axis_ = nullptr;
  QDoubleSpinBox* step_percent_ = nullptr;
  QLabel* message_ = nullptr;
  GainSet applied_;
  bool have_applied_ = false;
  bool marked_[protocol::kAxisCount][6] = {};
  // ticket -> (axis, gains sent)
  std::map<std::uint64_t, std::pair<protocol::Axis, AxisGains>> in_flight_;
  std::uint64_t drawn_version_ = ~std::uint64_t{0};
};

}  // namespace pingpose::gs::ui

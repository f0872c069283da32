#pragma once
// Flight commands: arm/disarm, take-off (height), land, hold, reset (leaves the latched
// emergency_stopped and crashed states) and the setpoint editor, each with the latest answer
// of the agent beside it, and the command log. A target typed into the editor is checked
// against the visibility envelope by the window (setEnvelopeVerdict).
#include <QWidget>
#include <functional>
#include <optional>

#include "pingpose/gs/operator_state.hpp"
#include "pingpose/gs/session.hpp"
#include "pingpose/gs/visibility.hpp"

class QPushButton;
class QColor;
class QDoubleSpinBox;
class QLabel;
class QListWidget;

namespace pingpose::gs::ui {

// Asks the operator to confirm (title, question); true to go ahead. Injectable so tests
// can answer offscreen.
using ConfirmFn = std::function<bool(const QString& title, const QString& text)>;
// Sends a command; returns its ticket (0: not connected).
using SendFn = std::function<std::uint64_t(const protocol::CommandBody& body)>;

class CommandsPanel : public QWidget {
  Q_OBJECT
 public:
  CommandsPanel(SendFn send, ConfirmFn* confirm, QWidget* parent = nullptr);
  // Updates the answer labels and the log from the session's command tracker, and enables
  // Reset in the states the agent accepts it in (emergency_stopped, crashed, idle, landed).
  // A final answer is cleared when the flight state changes more than
  // kResultKeptAfterChangeS after it (the state has moved on: "take_off: done" goes when
  // landing starts; "reset: accepted" stays through the change to idle it caused).
  void refresh(const GroundSession& session);
  // Forgets every answer and the log's content (a new session: a replay, an agent restart).
  void clearResults();
  static constexpr double kResultKeptAfterChangeS = 1.0;

  // The target typed into the setpoint editor: set once the operator edits a field, until
  // "From current" or until the agent accepts it as its set-point.
  std::optional<SetpointPose> typedTarget() const;
  // The envelope's verdict on moving the current set-point to typedTarget(): empty text
  // hides it; refused shows it as a warning.
  void setEnvelopeVerdict(const QString& text, bool refused);
  QWidget* verdictLabel() const;
  // The pre-arm checklist the Arm confirmation names the problems of.
  void setPreArm(PreArmChecklist list) { prearm_ = std::move(list); }

 private:
  void send(const protocol::CommandBody& body);
  QWidget* statusLabel(protocol::CommandKind kind);
  void showNotConnected(protocol::CommandKind kind);
  void setEditor(const SetpointPose& pose);

  SendFn send_;
  ConfirmFn* confirm_;
  QDoubleSpinBox* take_off_height_ = nullptr;
  QDoubleSpinBox* sp_[4] = {};
  QPushButton* reset_ = nullptr;
  QLabel* verdict_ = nullptr;
  PreArmChecklist prearm_;
  bool target_typed_ = false;
  bool filling_ = false;               // the editor is being set by the program, not typed
  std::uint64_t setpoint_ticket_ = 0;  // the last set_setpoint sent from the editor
  std::map<protocol::CommandKind, class ResultLabel*> status_;
  // Per kind: the ticket of the final answer and the agent time it was first seen final;
  // answers hidden because the state moved on after them.
  struct FinalSeen {
    std::uint64_t ticket = 0;
    std::uint64_t time_us = 0;
  };
  std::map<protocol::CommandKind, FinalSeen> final_seen_;
  std::map<protocol::CommandKind, std::uint64_t> hidden_;
  std::optional<protocol::FlightState> shown_state_;
  QListWidget* log_ = nullptr;
  std::uint64_t drawn_version_ = ~std::uint64_t{0};
  const GroundSession* last_session_ = nullptr;
};

// Colour of a phase for labels and the log.
QColor phaseColour(CommandPhase phase);

}  // namespace pingpose::gs::ui

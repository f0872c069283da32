#pragma once
// Flight commands: arm/disarm, take-off (height), land, hold and the setpoint editor, each
// with the latest answer of the agent beside it, and the command log.
#include <QWidget>
#include <functional>

#include "pingpose/gs/session.hpp"

class QPushButton;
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
  // Updates the answer labels and the log from the session's command tracker.
  void refresh(const GroundSession& session);

 private:
  void send(const protocol::CommandBody& body);
  QLabel* statusLabel(protocol::CommandKind kind);

  SendFn send_;
  ConfirmFn* confirm_;
  QDoubleSpinBox* take_off_height_ = nullptr;
  QDoubleSpinBox* sp_[4] = {};
  std::map<protocol::CommandKind, QLabel*> status_;
  QListWidget* log_ = nullptr;
  std::uint64_t drawn_version_ = ~std::uint64_t{0};
  const GroundSession* last_session_ = nullptr;
};

// Colour of a phase for labels and the log.
QColor phaseColour(CommandPhase phase);

}  // namespace pingpose::gs::ui

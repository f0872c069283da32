#pragma once
// The simulator's operator controls (the simulator command, PROTOCOL.md 5.7): put the vehicle
// on the floor somewhere (a reset there, which also clears a crash), back to the start pose
// (reset), wind on and off, one gust. Enabled only while connected to an agent that flies the
// simulator (its heartbeat says so); the agent refuses them otherwise. Each button has the
// latest answer beside it in a one-line label.
#include <QWidget>
#include <map>

#include "commands_panel.hpp"

class QDoubleSpinBox;
class QLabel;

namespace pingpose::gs::ui {

class ResultLabel;

class SimPanel : public QWidget {
  Q_OBJECT
 public:
  explicit SimPanel(SendFn send, QWidget* parent = nullptr);
  // Enables the controls for a live agent that simulates, and shows the answers.
  void refresh(const GroundSession& session, bool live);
  // Forgets the answers (a new session).
  void clearResults();

 private:
  void send(const protocol::CommandBody& body, const char* key);

  SendFn send_;
  QDoubleSpinBox* place_[3] = {};  // x m, y m, yaw deg
  QDoubleSpinBox* gust_[3] = {};   // speed m/s, direction deg, duration s
  QLabel* note_ = nullptr;
  QWidget* controls_ = nullptr;
  std::map<std::string, std::uint64_t> tickets_;  // button key -> its last command
  std::map<std::string, ResultLabel*> results_;
};

}  // namespace pingpose::gs::ui

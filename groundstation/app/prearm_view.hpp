#pragma once
// The pre-arm checklist (gs::preArmChecklist) as a row of coloured chips, "Pose: found,
// confidence 0.93" ..., each with the whole text in its tooltip. Arm asks again, naming
// what is not ready.
#include <QWidget>
#include <map>
#include <string>

#include "pingpose/gs/operator_state.hpp"

class QLabel;

namespace pingpose::gs::ui {

class PreArmView : public QWidget {
  Q_OBJECT
 public:
  explicit PreArmView(QWidget* parent = nullptr);
  void setChecklist(const PreArmChecklist& list);
  const PreArmChecklist& checklist() const { return list_; }

 private:
  PreArmChecklist list_;
  QLabel* title_ = nullptr;
  std::map<std::string, QLabel*> chips_;
};

}  // namespace pingpose::gs::ui

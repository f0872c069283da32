#pragma once
// The parameter manager: every key of the agent's configuration with its value, unit,
// range, default and description from the agent's schema (get_schema), the difference from
// the defaults in bold, edits range-checked as they are typed (red with the error) and
// marked until applied (yellow), "Apply live" for the keys the agent sets while running,
// "applies after restart" for the others, and files the agent reads as --config. A view of
// gs::ParameterModel, which the tests drive directly.
#include <QWidget>

#include "commands_panel.hpp"
#include "pingpose/gs/parameters.hpp"

class QCheckBox;
class QLabel;
class QLineEdit;
class QTableWidget;

namespace pingpose::gs::ui {

class ParamsPanel : public QWidget {
  Q_OBJECT
 public:
  enum Column { kKey, kValue, kUnit, kDefault, kRange, kApplies, kDescription, kColumns };

  ParamsPanel(SendFn send, ConfirmFn* confirm = nullptr, QWidget* parent = nullptr);
  // The schema text of get_schema; the error (also shown) names what is wrong.
  std::optional<std::string> setSchema(const std::string& yaml);
  void setSchema(std::vector<ParamSpec> schema);
  // The agent's configuration (get_config): values shown, pending edits kept.
  void setAgentConfig(const std::string& yaml);
  const ParameterModel& model() const { return model_; }
  // As typing into the value cell: the error, if any, is shown in the row and the panel.
  std::optional<std::string> editValue(const std::string& key, const std::string& text);
  // Sends the live edits (asking first about large gain steps); false when nothing was sent.
  bool applyLive();
  void revertAll();
  std::optional<std::string> saveFile(const QString& path, bool only_changed);
  std::optional<std::string> loadFile(const QString& path);
  // The row of a key (-1: none).
  int rowOf(const std::string& key) const;
  QTableWidget* table() const { return table_; }
  QString message() const;

 signals:
  void fetchRequested();

 private:
  void rebuild();
  void updateRow(int row);
  void updateFilter();
  void updateSummary();
  void showMessage(const QString& text, bool error);

  SendFn send_;
  ConfirmFn* confirm_;
  ParameterModel model_;
  QTableWidget* table_ = nullptr;
  QLineEdit* filter_ = nullptr;
  QCheckBox* only_changed_ = nullptr;
  QLabel* summary_ = nullptr;
  QLabel* message_ = nullptr;
  bool updating_ = false;  // rows being filled: cell changes are not edits
};

}  // namespace pingpose::gs::ui

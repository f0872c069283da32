#pragma once
// The log browser (docs/groundstation.md, "Logs"): the ground station's session files and the
// agent's onboard logs in two folders, with date, kind, duration, flights and notes (the
// Qt-free scanLogs()). Open replays one; Compare overlays a second run on the one shown (two
// selected: the first is opened, the second overlaid).
#include <QDialog>
#include <vector>

#include "pingpose/gs/log_catalog.hpp"

class QLineEdit;
class QPushButton;
class QTableWidget;
class QLabel;

namespace pingpose::gs::ui {

class LogBrowser : public QDialog {
  Q_OBJECT
 public:
  explicit LogBrowser(QWidget* parent = nullptr);

  void setFolders(const QString& sessions, const QString& onboard);
  QString sessionsFolder() const;
  QString onboardFolder() const;
  // Lists the folders again.
  void rescan();
  const std::vector<LogEntry>& entries() const { return entries_; }
  QTableWidget* table() const { return table_; }
  // Selects rows (tests; the operator clicks, Ctrl-clicks).
  void selectRows(const std::vector<int>& rows);
  // What the buttons do with the selection.
  void openSelected();
  void compareSelected();

 signals:
  void openRequested(const QString& path);
  // overlay on the run shown; base is empty when the run shown stays
  void compareRequested(const QString& base, const QString& overlay);

 private:
  std::vector<int> selectedRows() const;
  QLineEdit* sessions_ = nullptr;
  QLineEdit* onboard_ = nullptr;
  QTableWidget* table_ = nullptr;
  QLabel* summary_ = nullptr;
  QPushButton* open_ = nullptr;
  QPushButton* compare_ = nullptr;
  std::vector<LogEntry> entries_;
};

}  // namespace pingpose::gs::ui

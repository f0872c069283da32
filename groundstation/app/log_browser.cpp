#include "log_browser.hpp"

#include <QDialogButtonBox>
#include <QFileInfo>
#include <QGridLayout>
#include <QHeaderView>
#include <QItemSelectionModel>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

namespace pingpose::gs::ui {

namespace {
enum Column { kDate, kKind, kDuration, kFlights, kNotes, kFile, kColumns };

QString duration(double s) {
  const int total = static_cast<int>(std::lround(s));
  return total >= 3600 ? QString("%1:%2:%3")
                             .arg(total / 3600)
                             .arg(total / 60 % 60, 2, 10, QChar('0'))
                             .arg(total % 60, 2, 10, QChar('0'))
                       : QString("%1:%2").arg(total / 60).arg(total % 60, 2, 10, QChar('0'));
}
}  // namespace

LogBrowser::LogBrowser(QWidget* parent) : QDialog(parent) {
  setWindowTitle(tr("Logs"));
  setObjectName("logBrowser");
  resize(980, 460);
  auto* v = new QVBoxLayout(this);
  auto* folders = new QGridLayout;
  folders->addWidget(new QLabel(tr("Ground-station sessions:")), 0, 0);
  sessions_ = new QLineEdit;
  sessions_->setObjectName("sessionsFolderEdit");
  folders->addWidget(sessions_, 0, 1);
  folders->addWidget(new QLabel(tr("Agent's onboard logs:")), 1, 0);
  onboard_ = new QLineEdit;
  onboard_->setObjectName("onboardFolderEdit");
  onboard_->setToolTip(
      tr("Where pingpose-agent writes its onboard logs; copy them here from "
         "the vehicle"));
  folders->addWidget(onboard_, 1, 1);
  auto* rescan_button = new QPushButton(tr("Rescan"));
  rescan_button->setObjectName("rescanButton");
  folders->addWidget(rescan_button, 0, 2, 2, 1);
  v->addLayout(folders);

  table_ = new QTableWidget(0, kColumns);
  table_->setObjectName("logTable");
  table_->setHorizontalHeaderLabels(
      {tr("started (UTC)"), tr("kind"), tr("duration"), tr("flights"), tr("notes"), tr("file")});
  table_->verticalHeader()->setVisible(false);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::ExtendedSelection);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->horizontalHeader()->setSectionResizeMode(kNotes, QHeaderView::Stretch);
  table_->setWordWrap(false);
  v->addWidget(table_, 1);
  summary_ = new QLabel;
  summary_->setObjectName("logSummary");
  v->addWidget(summary_);

  auto* buttons = new QDialogButtonBox;
  open_ = buttons->addButton(tr("Open for replay"), QDialogButtonBox::ActionRole);
  open_->setObjectName("openLogButton");
  compare_ = buttons->addButton(tr("Compare (overlay)"), QDialogButtonBox::ActionRole);
  compare_->setObjectName("compareLogButton");
  compare_->setToolTip(
      tr("One selected: overlay it on the run shown. Two selected: replay the "
         "first and overlay the second. Aligned at the first take-off."));
  buttons->addButton(QDialogButtonBox::Close);
  v->addWidget(buttons);

  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::close);
  connect(rescan_button, &QPushButton::clicked, this, &LogBrowser::rescan);
  connect(open_, &QPushButton::clicked, this, &LogBrowser::openSelected);
  connect(compare_, &QPushButton::clicked, this, &LogBrowser::compareSelected);
  connect(table_, &QTableWidget::cellDoubleClicked, this, [this](int row, int) {
    selectRows({row});
    openSelected();
  });
  connect(table_->selectionModel(), &QItemSelectionModel::selectionChanged, this, [this] {
    const auto rows = selectedRows();
    open_->setEnabled(rows.size() == 1);
    compare_->setEnabled(rows.size() == 1 || rows.size() == 2);
  });
  open_->setEnabled(false);
  compare_->setEnabled(false);
}

void LogBrowser::setFolders(const QString& sessions, const QString& onboard) {
  sessions_->setText(sessions);
  onboard_->setText(onboard);
  rescan();
}

QString LogBrowser::sessionsFolder() const {
  return sessions_->text();
}
QString LogBrowser::onboardFolder() const {
  return onboard_->text();
}

void LogBrowser::rescan() {
  entries_ = scanLogs({sessions_->text().toStdString(), onboard_->text().toStdString()});
  table_->setRowCount(0);
  int unreadable = 0;
  for (const LogEntry& e : entries_) {
    const int row = table_->rowCount();
    table_->insertRow(row);
    const bool ok = e.error.empty();
    unreadable += ok ? 0 : 1;
    const QString kind = e.role == "ground_station" ? tr("GS session")
                         : e.role == "onboard"      ? tr("onboard log")
                                                    : QString::fromStdString(e.role);
    QStringList notes;
    for (const auto& n : e.notes) notes << QString::fromStdString(n);
    const QString cells[kColumns] = {
        ok ? QString::fromStdString(formatUtc(e.started_unix_us)) : tr("unreadable"),
        ok ? kind : QString(),
        ok ? duration(e.duration_s) : QString(),
        ok ? QString::number(e.flights) : QString(),
        ok ? notes.join(QStringLiteral("; ")) : QString::fromStdString(e.error),
        QFileInfo(QString::fromStdString(e.path)).fileName()};
    for (int c = 0; c < kColumns; ++c) {
      auto* item = new QTableWidgetItem(cells[c]);
      item->setToolTip(c == kNotes && ok ? notes.join('\n') : QString::fromStdString(e.path));
      if (!ok) item->setForeground(QColor(170, 0, 0));
      table_->setItem(row, c, item);
    }
  }
  summary_->setText(tr("%1 logs%2")
                        .arg(entries_.size())
                        .arg(unreadable
                                 ? tr(", %1 unreadable (the notes column says why)").arg(unreadable)
                                 : QString()));
}

std::vector<int> LogBrowser::selectedRows() const {
  std::vector<int> rows;
  for (const QModelIndex& i : table_->selectionModel()->selectedRows()) rows.push_back(i.row());
  std::sort(rows.begin(), rows.end());
  return rows;
}

void LogBrowser::selectRows(const std::vector<int>& rows) {
  table_->clearSelection();
  for (int r : rows)
    table_->selectionModel()->select(table_->model()->index(r, 0),
                                     QItemSelectionModel::Select | QItemSelectionModel::Rows);
}

void LogBrowser::openSelected() {
  const auto rows = selectedRows();
  if (rows.size() != 1) return;
  emit openRequested(QString::fromStdString(entries_[static_cast<std::size_t>(rows[0])].path));
}

void LogBrowser::compareSelected() {
  const auto rows = selectedRows();
  auto path = [this](int r) {
    return QString::fromStdString(entries_[static_cast<std::size_t>(r)].path);
  };
  if (rows.size() == 1) emit compareRequested(QString(), path(rows[0]));
  if (rows.size() == 2) emit compareRequested(path(rows[0]), path(rows[1]));
}

}  // namespace pingpose::gs::ui

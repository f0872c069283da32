#pragma once
// Runs one session export (CSV, MCAP or report) on a worker std::thread so the window stays
// responsive: progress and the end are signalled on the GUI thread (queued), cancel() sets
// ExportControl::cancel (the exporter then removes its output). The window drives a
// QProgressDialog from it; tests wait for finished() without any dialog.
#include <QObject>
#include <QString>
#include <atomic>
#include <memory>
#include <thread>

#include "pingpose/session/export.hpp"
#include "pingpose/session/reader.hpp"

namespace pingpose::gs::ui {

enum class ExportKind { kCsv, kMcap, kReport };
const char* toString(ExportKind kind);

class ExportRunner : public QObject {
  Q_OBJECT
 public:
  // path: a directory for CSV, a file otherwise. overwrite: write over an existing output
  // (the operator confirmed it); otherwise the export fails with "PATH exists".
  ExportRunner(std::shared_ptr<const session::SessionReader> reader, ExportKind kind, QString path,
               bool overwrite = false, QObject* parent = nullptr);
  ~ExportRunner() override;  // cancels and joins a running export

  // Starts the worker; once only.
  void start();
  void cancel() { cancel_ = true; }
  bool running() const { return running_; }
  ExportKind kind() const { return kind_; }
  const QString& path() const { return path_; }
  // After finished(): the outcome.
  bool succeeded() const { return ok_; }
  const QString& message() const { return message_; }
  const session::ExportStats& stats() const { return stats_; }

 signals:
  void progressChanged(double fraction);  // 0..1, at most every 1 %
  void finished(bool ok, const QString& message);

 private:
  void run();

  std::shared_ptr<const session::SessionReader> reader_;
  ExportKind kind_;
  QString path_;
  bool overwrite_ = false;
  std::thread thread_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> running_{false};
  std::atomic<int> reported_percent_{-1};
  bool ok_ = false;
  QString message_;
  session::ExportStats stats_;
};

}  // namespace pingpose::gs::ui

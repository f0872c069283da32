#include "export_runner.hpp"

#include <QMetaObject>

namespace pingpose::gs::ui {

const char* toString(ExportKind kind) {
  switch (kind) {
    case ExportKind::kCsv:
      return "CSV";
    case ExportKind::kMcap:
      return "MCAP";
    case ExportKind::kReport:
      return "report";
  }
  return "?";
}

ExportRunner::ExportRunner(std::shared_ptr<const session::SessionReader> reader, ExportKind kind,
                           QString path, bool overwrite, QObject* parent)
    : QObject(parent),
      reader_(std::move(reader)),
      kind_(kind),
      path_(std::move(path)),
      overwrite_(overwrite) {}

ExportRunner::~ExportRunner() {
  cancel_ = true;
  if (thread_.joinable()) thread_.join();
}

void ExportRunner::start() {
  if (thread_.joinable() || running_) return;
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void ExportRunner::run() {
  session::ExportControl control;
  control.cancel = &cancel_;
  control.overwrite = overwrite_;
  control.on_progress = [this](double fraction) {
    const int percent = static_cast<int>(fraction * 100);
    if (reported_percent_.exchange(percent) == percent) return;
    QMetaObject::invokeMethod(
        this, [this, fraction] { emit progressChanged(fraction); }, Qt::QueuedConnection);
  };
  const std::string path = path_.toStdString();
  Result<session::ExportStats> result = Result<session::ExportStats>::failure("not run");
  switch (kind_) {
    case ExportKind::kCsv:
      result = session::exportCsv(*reader_, path, control);
      break;
    case ExportKind::kMcap:
      result = session::exportMcap(*reader_, path, {}, control);
      break;
    case ExportKind::kReport:
      result = session::exportReport(*reader_, path, control);
      break;
  }
  const bool ok = result.ok();
  session::ExportStats stats = ok ? result.value() : session::ExportStats{};
  QString message =
      ok ? tr("%1 export written to %2 (%3 bytes)")
               .arg(toString(kind_), path_)
               .arg(static_cast<qulonglong>(stats.bytes))
         : tr("%1 export failed: %2").arg(toString(kind_), QString::fromStdString(result.error()));
  // The outcome is handed over on the GUI thread, after which the worker is joined there.
  QMetaObject::invokeMethod(
      this,
      [this, ok, stats = std::move(stats), message] {
        if (thread_.joinable()) thread_.join();
        ok_ = ok;
        stats_ = stats;
        message_ = message;
        running_ = false;
        emit finished(ok, message);
      },
      Qt::QueuedConnection);
}

}  // namespace pingpose::gs::ui

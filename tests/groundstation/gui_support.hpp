#pragma once
// Shared helpers of the window tests (QtTest): a named child that must exist, and a
// synthetic session file to replay.
#include <QObject>
#include <QString>
#include <QtGlobal>

#include "pingpose/session/synthetic.hpp"

namespace pingpose::gs::test {

// The child named name; a missing one ends the test run (a renamed widget, not a failure
// of the behaviour under test).
template <class T>
T* child(QObject& w, const char* name) {
  T* c = w.findChild<T*>(name);
  if (!c) qFatal("no widget %s", name);
  return c;
}

// Writes a synthetic flight session (session/synthetic.hpp) of duration_s to path, flushed
// at record times only; false when it cannot be written.
inline bool writeSyntheticSessionFile(const QString& path, double duration_s,
                                      session::SyntheticSessionCounts* counts = nullptr) {
  session::SessionWriterConfig wc;
  wc.background_flush = false;
  wc.sync_on_close = false;
  auto writer = session::SessionWriter::create(path.toStdString(), wc);
  if (!writer.ok()) return false;
  session::SyntheticSessionConfig sc;
  sc.duration_s = duration_s;
  auto written = session::writeSyntheticSession(*writer.value(), sc);
  writer.value()->close();
  if (!written.ok()) return false;
  if (counts) *counts = written.value();
  return true;
}

}  // namespace pingpose::gs::test

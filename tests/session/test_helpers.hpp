#pragma once
// Shared helpers of the session tests: temporary directories and synthetic sessions.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

#include "pingpose/session/reader.hpp"
#include "pingpose/session/synthetic.hpp"
#include "pingpose/session/writer.hpp"
#include "temp_dir.hpp"

namespace pingpose::session::test {

// A fresh directory under the system temp dir, removed at destruction.
struct TempDir : test_support::TempDir {
  TempDir() : test_support::TempDir("session-test") {}
};

inline SessionWriterConfig testWriterConfig() {
  SessionWriterConfig c;
  c.writer_name = "test_session";
  c.background_flush = false;  // deterministic: record-time flushes only
  c.sync_on_close = false;
  return c;
}

inline SyntheticSessionCounts writeSynthetic(const std::string& path,
                                             const SyntheticSessionConfig& config) {
  auto w = SessionWriter::create(path, testWriterConfig());
  EXPECT_TRUE(w.ok()) << w.error();
  auto counts = writeSyntheticSession(*w.value(), config);
  EXPECT_TRUE(counts.ok()) << counts.error();
  w.value()->close();
  return counts.value();
}

}  // namespace pingpose::session::test

// Record cost (CPU time per second of 60 Hz telemetry + 10 Hz thumbnails) and export times
// of a synthetic 10-minute session. A quick measurement program, not a test.
#include <time.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "pingpose/session/export.hpp"
#include "pingpose/session/synthetic.hpp"

namespace ps = pingpose::session;

namespace {
double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}
double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "/tmp/pingpose-session-measure";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (bool datagrams : {true, false}) {
    // Record cost: only the writer's work, so the synthetic data is pre-generated in a
    // first session and replayed from memory through a second writer.
    ps::SessionWriterConfig wc;
    wc.overwrite = true;
    const std::string src = dir + "/src.ppsession";
    {
      auto w = ps::SessionWriter::create(src, wc);
      ps::SyntheticSessionConfig sc;
      sc.duration_s = 120;
      sc.as_datagrams = datagrams;
      if (!w || !ps::writeSyntheticSession(*w.value(), sc)) return 1;
    }
    auto r = ps::SessionReader::open(src);
    if (!r) return 1;
    const auto& session = *r.value();
    std::vector<ps::RecordView> records;
    for (std::size_t i = 0; i < session.recordCount(); ++i) records.push_back(session.record(i));
    auto w = ps::SessionWriter::create(dir + "/copy.ppsession", wc);
    const double c0 = cpuSeconds();
    for (const auto& v : records) w.value()->writeRecord(v.type, v.time_us, v.payload);
    w.value()->flush();
    const double cpu = cpuSeconds() - c0;
    const double data_s = static_cast<double>(session.endUs() - session.startUs()) * 1e-6;
    std::printf(
        "record (%s): %zu records, %.1f MB, %.3f ms CPU per second of data = %.4f %% of a core\n",
        datagrams ? "datagrams" : "messages", records.size(),
        static_cast<double>(w.value()->stats().bytes) / 1e6, cpu / data_s * 1e3,
        cpu / data_s * 100);
  }
  {
    ps::SessionWriterConfig wc;
    wc.overwrite = true;
    const std::string path = dir + "/ten_minutes.ppsession";
    {
      auto w = ps::SessionWriter::create(path, wc);
      ps::SyntheticSessionConfig sc;
      sc.duration_s = 600;
      if (!w || !ps::writeSyntheticSession(*w.value(), sc)) return 1;
    }
    double t0 = wallSeconds();
    auto r = ps::SessionReader::open(path);
    if (!r) return 1;
    std::printf("open + index 10 min: %.3f s (%llu bytes, %zu items)\n", wallSeconds() - t0,
                static_cast<unsigned long long>(r.value()->fileBytes()), r.value()->itemCount());
    ps::ExportControl again;  // the measurement writes over its previous run
    again.overwrite = true;
    t0 = wallSeconds();
    auto m = ps::exportMcap(*r.value(), dir + "/ten_minutes.mcap", {}, again);
    std::printf("mcap export 10 min: %.3f s (%llu bytes) %s\n", wallSeconds() - t0,
                static_cast<unsigned long long>(m ? m->bytes : 0), m ? "" : m.error().c_str());
    t0 = wallSeconds();
    auto c = ps::exportCsv(*r.value(), dir + "/csv", again);
    std::printf("csv export 10 min: %.3f s (%llu bytes) %s\n", wallSeconds() - t0,
                static_cast<unsigned long long>(c ? c->bytes : 0), c ? "" : c.error().c_str());
  }
  return 0;
}

// pingpose-export: session file -> CSV directory, MCAP file, markdown report, or a summary.
// Exit status: 0 done, 1 an export or the file failed, 2 bad arguments.
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include <unistd.h>

#include "pingpose/session/export.hpp"
#include "pingpose/session/reader.hpp"

namespace ps = pingpose::session;

namespace {

const char* kUsage =
    "usage: pingpose-export SESSION [--csv DIR] [--mcap FILE] [--report FILE.md] [--info]\n"
    "                       [--force] [--quiet]\n"
    "  --csv DIR        one CSV per stream (units in the header row) and the thumbnails\n"
    "  --mcap FILE      MCAP (zstd chunks, indexed, JSON + JSON Schema) for Foxglove/PlotJuggler\n"
    "  --report FILE.md the paper's Tables 1-3 for the session's phases\n"
    "  --info           print record and item counts and any file damage (also the default)\n"
    "  --force          write over an existing output (refused without it)\n"
    "  --quiet          no progress and no summary lines\n"
    "exit status: 0 done, 1 failed, 2 bad arguments\n";

// A percentage redrawn in place with \r on a terminal only: into a file or a pipe it would be
// one line of carriage returns, and the summary line after each export says enough there.
void progress(const char* what, double f, bool quiet) {
  static const bool terminal = isatty(STDERR_FILENO) == 1;
  if (quiet || !terminal) return;
  std::fprintf(stderr, "\r%s %3d%%", what, static_cast<int>(f * 100));
  if (f >= 1.0) std::fprintf(stderr, "\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::optional<std::string> session_path, csv, mcap, report;
  bool info = false, quiet = false, force = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::optional<std::string> {
      if (i + 1 >= argc) return std::nullopt;
      return std::string(argv[++i]);
    };
    if (a == "--csv" || a == "--mcap" || a == "--report") {
      auto v = next();
      if (!v) {
        std::cerr << "pingpose-export: " << a << " takes a path\n" << kUsage;
        return 2;
      }
      (a == "--csv" ? csv : a == "--mcap" ? mcap : report) = *v;
    } else if (a == "--info") {
      info = true;
    } else if (a == "--force" || a == "-f") {
      force = true;
    } else if (a == "--quiet" || a == "-q") {
      quiet = true;
    } else if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "pingpose-export: unknown option " << a << "\n" << kUsage;
      return 2;
    } else if (!session_path) {
      session_path = a;
    } else {
      std::cerr << "pingpose-export: one SESSION only\n" << kUsage;
      return 2;
    }
  }
  if (!session_path) {
    std::cerr << "pingpose-export: no SESSION\n" << kUsage;
    return 2;
  }
  if (!csv && !mcap && !report) info = true;

  auto opened = ps::SessionReader::open(*session_path);
  if (!opened) {
    std::cerr << "pingpose-export: " << opened.error() << "\n";
    return 1;
  }
  const ps::SessionReader& session = *opened.value();
  for (const auto& issue : session.issues())
    std::cerr << "pingpose-export: warning: " << *session_path << ": " << issue.message << "\n";

  if (info) {
    std::cout << "session " << *session_path << "\n"
              << "  writer " << session.header().writer_name << " "
              << session.header().writer_version << ", created_unix_us "
              << session.header().created_unix_us << "\n"
              << "  records " << session.recordCount() << ", bytes " << session.fileBytes()
              << ", duration " << static_cast<double>(session.endUs() - session.startUs()) * 1e-6
              << " s, issues " << session.issues().size() << "\n";
    for (int k = 0; k < ps::kItemKindCount; ++k)
      std::cout << "  " << ps::toString(static_cast<ps::ItemKind>(k)) << " "
                << session.countOf(static_cast<ps::ItemKind>(k)) << "\n";
  }
  int status = 0;
  auto report_result = [&](const char* what, const pingpose::Result<ps::ExportStats>& r) {
    if (!r) {
      const bool exists = r.error().ends_with(" exists: not overwritten");
      std::cerr << "pingpose-export: " << what << ": " << r.error()
                << (exists ? " (--force writes over it)" : "") << "\n";
      status = 1;
      return;
    }
    if (quiet) return;
    std::cerr << what << ": " << r->bytes << " bytes;";
    for (const auto& [name, n] : r->counts) std::cerr << " " << name << " " << n << ";";
    std::cerr << "\n";
  };
  if (csv) {
    ps::ExportControl c;
    c.overwrite = force;
    c.on_progress = [&](double f) { progress("csv", f, quiet); };
    report_result("csv", ps::exportCsv(session, *csv, c));
  }
  if (mcap) {
    ps::ExportControl c;
    c.overwrite = force;
    c.on_progress = [&](double f) { progress("mcap", f, quiet); };
    report_result("mcap", ps::exportMcap(session, *mcap, {}, c));
  }
  if (report) {
    ps::ExportControl c;
    c.overwrite = force;
    report_result("report", ps::exportReport(session, *report, c));
  }
  return status;
}

#pragma once
// Helpers shared by the tests that write files and run the external checkers: a fresh
// temporary directory, and a command's output and exit status.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

namespace pingpose::test_support {

// A fresh directory under the system temp dir ("pingpose-PREFIX-PID-RANDOM"), removed at
// destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "test") {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("pingpose-" + prefix + "-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Runs command through the shell; its standard output, and *status as pclose() gives it
// (-1 when it could not start).
inline std::string runCommand(const std::string& command, int* status) {
  std::string out;
  std::FILE* p = ::popen(command.c_str(), "r");
  if (!p) {
    *status = -1;
    return out;
  }
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  *status = ::pclose(p);
  return out;
}

}  // namespace pingpose::test_support

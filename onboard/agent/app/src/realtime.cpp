#include "pingpose/agent/realtime.hpp"

#include <alloca.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <opencv2/core.hpp>

namespace pingpose::agent {

namespace {

std::string limitText(int resource, const char* unit, unsigned long long scale) {
  rlimit l{};
  if (getrlimit(resource, &l) != 0) return "unknown";
  if (l.rlim_cur == RLIM_INFINITY) return "unlimited";
  return std::to_string(static_cast<unsigned long long>(l.rlim_cur) / scale) + unit;
}

std::string cpuListText(const std::vector<int>& cpus) {
  std::string s;
  for (int c : cpus) {
    if (!s.empty()) s += ',';
    s += std::to_string(c);
  }
  return s;
}

// The CPUs the calling thread may run on, as "0-3,6".
std::string allowedCpusText() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return "unknown";
  std::string s;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (!CPU_ISSET(c, &set)) continue;
    int end = c;
    while (end + 1 < CPU_SETSIZE && CPU_ISSET(end + 1, &set)) ++end;
    if (!s.empty()) s += ',';
    s += std::to_string(c);
    if (end > c) {
      s += '-';
      s += std::to_string(end);
    }
    c = end;
  }
  return s;
}

// Touches `bytes` of stack below the caller's frame so the loop's deeper calls find them
// mapped (and, with mlockall, locked).
__attribute__((noinline)) void touchStack(std::size_t bytes) {
  auto* p = static_cast<volatile char*>(alloca(bytes));
  const long page = sysconf(_SC_PAGESIZE);
  for (std::size_t i = 0; i < bytes; i += static_cast<std::size_t>(page)) p[i] = 0;
  p[bytes - 1] = 0;
}

// The calling thread's stack size in bytes, 0 when unknown.
std::size_t stackSize() {
  pthread_attr_t attr;
  if (pthread_getattr_np(pthread_self(), &attr) != 0) return 0;
  std::size_t size = 0;
  if (pthread_attr_getstacksize(&attr, &size) != 0) size = 0;
  pthread_attr_destroy(&attr);
  return size;
}

// Records a setting that could not be applied; true when that stops the agent.
bool noteFailure(std::string message, const char* fallback, const RealtimeOptions& o,
                 RealtimeReport* report) {
  report->failed.push_back(std::move(message) + "; " +
                           (o.required ? "stopping (agent.realtime.required)" : fallback));
  return o.required;
}

}  // namespace

std::optional<std::string> lockProcessMemory(const RealtimeOptions& o, RealtimeReport* report) {
  RealtimeReport& rep = *report;
  if (o.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      // Freed memory stays mapped (and locked), so a later allocation does not fault.
      mallopt(M_TRIM_THRESHOLD, -1);
      mallopt(M_MMAP_MAX, 0);
      rep.applied.push_back("memory locked");
    } else {
      const int err = errno;
      munlockall();
      if (noteFailure(
              "agent.realtime.lock_memory: mlockall(MCL_CURRENT | MCL_FUTURE): " +
                  std::string(std::strerror(err)) +
                  "; grant CAP_IPC_LOCK or an RLIMIT_MEMLOCK above the agent's size "
                  "(now " +
                  limitText(RLIMIT_MEMLOCK, " KiB", 1024) +
                  "; limits.conf 'USER - memlock unlimited', systemd LimitMEMLOCK=infinity), "
                  "or run as root (docs/realtime.md)",
              "continuing with pageable memory", o, report))
        return rep.failed.back();
    }
  }
  return std::nullopt;
}

std::optional<std::string> applyLoopThreadSettings(const RealtimeOptions& o,
                                                   RealtimeReport* report) {
  RealtimeReport& rep = *report;
  bool pinned = false;
  if (!o.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int c : o.cpus) CPU_SET(c, &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (err == 0) {
      rep.applied.push_back("CPUs " + cpuListText(o.cpus));
      pinned = true;
    } else if (noteFailure("agent.realtime.cpus: cannot pin the loop thread to CPUs " +
                               cpuListText(o.cpus) + ": " + std::strerror(err) +
                               "; list CPUs that are online and in the agent's cpuset (here " +
                               allowedCpusText() + ") (docs/realtime.md)",
                           "continuing on any CPU", o, report)) {
      return rep.failed.back();
    }
  }

  if (o.priority > 0) {
    sched_param p{};
    p.sched_priority = o.priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    if (err == 0) {
      rep.applied.push_back("SCHED_FIFO priority " + std::to_string(o.priority));
      rep.fifo = true;
    } else if (noteFailure("agent.realtime.priority: cannot run the loop thread at SCHED_FIFO "
                           "priority " +
                               std::to_string(o.priority) + ": " + std::strerror(err) +
                               "; grant CAP_SYS_NICE or an RLIMIT_RTPRIO of at least " +
                               std::to_string(o.priority) + " (now " +
                               limitText(RLIMIT_RTPRIO, "", 1) + "; limits.conf 'USER - rtprio " +
                               std::to_string(o.priority) + "', systemd LimitRTPRIO=" +
                               std::to_string(o.priority) + "), or run as root (docs/realtime.md)",
                           "continuing with normal scheduling", o, report)) {
      return rep.failed.back();
    }
  }

  if (rep.fifo || pinned) {
    // OpenCV's worker pool (the thumbnails' colour conversion) would be started by this
    // thread later and inherit its priority and CPUs.
    cv::setNumThreads(0);
    rep.applied.push_back("OpenCV on this thread only");
  }

  if (o.prefault_stack_kb > 0) {
    const std::size_t bytes = static_cast<std::size_t>(o.prefault_stack_kb) * 1024;
    const std::size_t size = stackSize();
    if (size != 0 && bytes <= size / 2) {
      touchStack(bytes);
      rep.applied.push_back("stack " + std::to_string(o.prefault_stack_kb) + " KiB pre-faulted");
    } else if (noteFailure(
                   "agent.realtime.prefault_stack_kb: " + std::to_string(o.prefault_stack_kb) +
                       " KiB is more than half the loop thread's stack (" +
                       (size ? std::to_string(size / 1024) + " KiB" : "unknown") +
                       "); lower it or raise the stack limit (ulimit -s)",
                   "stack not pre-faulted", o, report)) {
      return rep.failed.back();
    }
  }
  return std::nullopt;
}

}  // namespace pingpose::agent

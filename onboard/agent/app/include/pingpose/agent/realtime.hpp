#pragma once
// agent.realtime.*: how the loop thread is scheduled when agent.clock is realtime
// (docs/realtime.md): SCHED_FIFO priority, locked memory, CPU affinity, a pre-faulted stack.
#include <optional>
#include <string>
#include <vector>

#include "pingpose/common/config_range.hpp"

namespace pingpose::agent {

struct RealtimeOptions {
  int priority = 0;          // SCHED_FIFO priority 1..99 of the loop thread; 0: normal scheduling
  bool lock_memory = false;  // mlockall(MCL_CURRENT | MCL_FUTURE)
  std::vector<int> cpus;     // CPUs the loop thread may run on; empty: any
  int prefault_stack_kb = 256;  // stack touched once before the loop; 0: none
  bool required = false;        // a setting that cannot be applied stops the agent

  // Whether any setting asks for more than normal scheduling.
  bool any() const { return priority > 0 || lock_memory || !cpus.empty(); }
  std::optional<std::string> validate() const;  // keys relative to agent.realtime
};

template <class V>
void visitFields(V& v, RealtimeOptions& o) {
  v.integer("priority", o.priority, IntRange{0, 99});
  v.boolean("lock_memory", o.lock_memory);
  v.integerList("cpus", o.cpus, IntRange{0, 1023});
  v.integer("prefault_stack_kb", o.prefault_stack_kb, IntRange{0, 4096});
  v.boolean("required", o.required);
}

// What was applied: a line per setting applied, and per setting that could not be applied
// one line naming its key, the error and what to grant.
struct RealtimeReport {
  std::vector<std::string> applied;
  std::vector<std::string> failed;
  bool fifo = false;  // the loop thread runs SCHED_FIFO
};

// Both: a setting that cannot be applied is left as it was and its line added to
// report->failed; with `required` that line is returned as the error.

// lock_memory, for the whole process. Before the parts are built: locking faults in every
// mapping, which takes long enough to delay the first ticks, and MCL_FUTURE locks what the
// parts map later.
std::optional<std::string> lockProcessMemory(const RealtimeOptions& options,
                                             RealtimeReport* report);
// cpus, priority and prefault_stack_kb, for the calling thread: the loop's. Threads it creates
// afterwards inherit priority and affinity, so it runs after the link's and the log's threads
// started.
std::optional<std::string> applyLoopThreadSettings(const RealtimeOptions& options,
                                                   RealtimeReport* report);

}  // namespace pingpose::agent

# pingpose-bench-gs: replot time of a 10-minute window of 60 Hz telemetry and memory after
# a simulated 1-hour session (docs/groundstation.md, "Targets").
find_package(benchmark QUIET)
if(NOT benchmark_FOUND OR NOT TARGET pingpose_gs_gui)
  message(STATUS "pingpose-bench-gs not built (Google Benchmark or the GUI missing)")
  return()
endif()
add_executable(pingpose-bench-gs gs_bench.cpp)
target_link_libraries(pingpose-bench-gs PRIVATE pingpose_gs_gui benchmark::benchmark)

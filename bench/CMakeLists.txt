add_subdirectory(gs)  # builds only where the GUI does
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "Benchmarks not built (Google Benchmark missing)")
  return()
endif()

# The MAVLink codec (docs/mavlink.md).
add_executable(pingpose-bench-mavlink mavlink_bench.cpp)
target_link_libraries(pingpose-bench-mavlink PRIVATE pingpose_mavlink benchmark::benchmark)

if(NOT TARGET pingpose_eval)
  message(STATUS "Estimator benchmarks not built (the renderer missing)")
  return()
endif()
find_library(APRILTAG_LIBRARY apriltag)
# Debian's libapriltag exports the detector; image and matrix helpers are in -utils.
find_library(APRILTAG_UTILS_LIBRARY apriltag-utils)
find_path(APRILTAG_INCLUDE_DIR apriltag/apriltag.h)
if(NOT APRILTAG_LIBRARY OR NOT APRILTAG_UTILS_LIBRARY OR NOT APRILTAG_INCLUDE_DIR)
  message(FATAL_ERROR "libapriltag-dev is needed for the benchmark baseline (scripts/install-deps.sh)")
endif()

add_executable(pingpose-bench-estimator estimator_bench.cpp)
target_include_directories(pingpose-bench-estimator PRIVATE ${APRILTAG_INCLUDE_DIR})
target_link_libraries(pingpose-bench-estimator PRIVATE
  pingpose_eval benchmark::benchmark ${APRILTAG_LIBRARY} ${APRILTAG_UTILS_LIBRARY} ${OpenCV_LIBS})

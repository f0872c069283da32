# Google Highway for the scan's SIMD pre-test (Debian libhwy-dev); its CMake package is
# found by the architecture's multiarch path in a cross build too.
find_package(hwy 1.0 CONFIG REQUIRED)

add_library(pingpose_detector STATIC
  src/detector.cpp
  src/colour_table.cpp
  src/scan.cpp
  src/scan_simd.cpp
  src/regions.cpp
  src/subpixel_edges.cpp
  src/circle_fit.cpp
)
target_include_directories(pingpose_detector PUBLIC include)
# The stage headers for the detector's own sources and its stage tests; scan_simd.cpp
# re-includes itself through foreach_target.h by this path.
target_include_directories(pingpose_detector PRIVATE src)
target_link_libraries(pingpose_detector PUBLIC pingpose_common Eigen3::Eigen PRIVATE hwy::hwy)

# Helpers shared by several test binaries.

# The allocation counter of the no-allocation tests (alloc_counter.hpp). It replaces the global
# operator new of any binary that links it; the counter functions live in the same object, so
# a test that calls them always pulls the replacement in.
add_library(pingpose_test_alloc STATIC alloc_counter.cpp)
target_include_directories(pingpose_test_alloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# Header-only helpers (temp_dir.hpp): a temporary directory and a command's output.
add_library(pingpose_test_support INTERFACE)
target_include_directories(pingpose_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

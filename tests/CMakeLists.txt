add_subdirectory(support)

# Each module's tests live in tests/<module>/ with their own CMakeLists.txt.
# tests/groundstation builds the GUI's tests only where the GUI is built.
foreach(module common protocol mavlink detector pose estimator colour_calib render sim control agent session groundstation tools)
  add_subdirectory(${module})
endforeach()

# One target per module; each module's directory owns its CMakeLists.txt.
foreach(module detector pose estimator colour_calib sim/render sim/dynamics control agent tools)
  add_subdirectory(${module})
endforeach()

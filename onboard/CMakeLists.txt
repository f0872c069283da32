# One target per module; each module's directory owns its CMakeLists.txt.
foreach(module detector pose estimator sim/render sim/dynamics control agent tools)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt" AND NOT "${module}" IN_LIST PINGPOSE_SKIP_MODULES)
    add_subdirectory(${module})
  endif()
endforeach()

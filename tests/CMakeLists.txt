# Each module's tests live in tests/<module>/ with their own CMakeLists.txt.
foreach(module common protocol detector pose estimator render sim control agent ctl session groundstation tools)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt" AND NOT "${module}" IN_LIST PINGPOSE_SKIP_MODULES)
    add_subdirectory(${module})
  endif()
endforeach()

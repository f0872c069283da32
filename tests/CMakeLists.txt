add_subdirectory(support)

# Each module's tests live in tests/<module>/ with their own CMakeLists.txt.
foreach(module common protocol detector pose estimator render sim control agent session groundstation tools)
  if(NOT "${module}" IN_LIST PINGPOSE_SKIP_MODULES)
    add_subdirectory(${module})
  endif()
endforeach()

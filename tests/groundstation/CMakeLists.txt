# The ground station: GoogleTest for the Qt-free core, QtTest for the GUI.
if(NOT TARGET pingpose_gs_core)
  return()
endif()
pingpose_add_test(test_gs_core
  SOURCES test_store.cpp test_statistics.cpp test_gains.cpp test_reprojection.cpp
          test_session.cpp test_link_client.cpp
  LIBS pingpose_gs_core)

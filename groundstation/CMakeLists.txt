# pingpose-gs, the ground station (docs/groundstation.md): a Qt-free core (link handling,
# telemetry store, statistics, command tracking, reprojection, gain presets), pingpose-ctl
# (Qt-free) and the Qt 6 Widgets GUI on top of the core. Qt is used only below
# groundstation/app (and its tests/bench). PINGPOSE_SKIP_MODULES=groundstation leaves out the
# GUI only.
add_subdirectory(core)
add_subdirectory(ctl)

if("groundstation" IN_LIST PINGPOSE_SKIP_MODULES)
  message(STATUS "pingpose-gs GUI left out (PINGPOSE_SKIP_MODULES)")
  return()
endif()
# QCustomPlot's exported target links Qt6::PrintSupport, which must be found first.
find_package(Qt6 QUIET COMPONENTS Widgets PrintSupport)
if(Qt6_FOUND)
  find_package(QCustomPlotQt6 QUIET)
endif()
if(Qt6_FOUND AND QCustomPlotQt6_FOUND)
  add_subdirectory(app)
else()
  message(STATUS "pingpose-gs GUI not built (Qt 6 Widgets, PrintSupport or QCustomPlotQt6 missing)")
endif()

# pingpose-gs, the ground station (docs/groundstation.md): a Qt-free core (link handling,
# telemetry store, statistics, command tracking, reprojection, gain presets) and the Qt 6
# Widgets GUI on top of it. Qt is used only below groundstation/ (and its tests/bench).
add_subdirectory(core)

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

# pingpose-ctl (ctl/) is added by the top-level CMakeLists.txt, also where this folder is not.

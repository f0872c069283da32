# The GUI: a library (the QtTest and the benchmark drive the same widgets) and the program.
set(CMAKE_AUTOMOC ON)
add_library(pingpose_gs_gui STATIC
  autopilot_view.cpp
  camera_view.cpp
  commands_panel.cpp
  export_runner.cpp
  gains_panel.cpp
  log_browser.cpp
  help.cpp
  main_window.cpp
  plot_style.cpp
  plot_workspace.cpp
  params_panel.cpp
  plots_view.cpp
  prearm_view.cpp
  result_label.cpp
  sim_panel.cpp
  stale_overlay.cpp
  stats_panel.cpp
  step_overlay_view.cpp
  trajectory_view.cpp
)
target_include_directories(pingpose_gs_gui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pingpose_gs_gui PUBLIC pingpose_gs_core Qt6::Widgets
  QCustomPlotQt6::QCustomPlotQt6)

add_executable(pingpose-gs main.cpp)
target_link_libraries(pingpose-gs PRIVATE pingpose_gs_gui)

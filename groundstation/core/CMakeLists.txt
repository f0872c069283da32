# Qt-free: unit tests drive it directly, and other ground stations can reuse it.
add_library(pingpose_gs_core STATIC
  src/address.cpp
  src/autopilot_panel.cpp
  src/command_tracker.cpp
  src/config_sync.cpp
  src/event_fold.cpp
  src/gains.cpp
  src/link_client.cpp
  src/link_health.cpp
  src/log_catalog.cpp
  src/plot_fields.cpp
  src/plot_layout.cpp
  src/operator_state.cpp
  src/parameters.cpp
  src/recording.cpp
  src/replay_source.cpp
  src/reprojection.cpp
  src/scene.cpp
  src/session.cpp
  src/statistics.cpp
  src/step_overlay.cpp
  src/telemetry_store.cpp
  src/visibility.cpp
)
target_include_directories(pingpose_gs_core PUBLIC include)
target_link_libraries(pingpose_gs_core PUBLIC pingpose_protocol pingpose_session pingpose_control
  pingpose_common Threads::Threads
  PRIVATE yaml-cpp)

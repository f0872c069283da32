# The onboard agent, in the layers its folders show (onboard/agent/README.md):
#   core/     camera -> estimator -> pose filter -> flight manager -> vehicle link; no
#             simulator, link or file-format code
#   camera/   real camera sources (V4L2, GStreamer, video files, image sequences)
#   vehicle/  real vehicle links: none, MAVLink 2 (PX4, ArduPilot)
#   sim/      the simulator as camera, vehicle and truth; the paper's scenarios
#   link/     telemetry and the ground-station link server
#   app/      the configuration file, the runtime that builds the parts, the onboard log,
#             and pingpose-agent itself
add_library(pingpose_agent_core STATIC
  core/src/agent.cpp
  core/src/core_config.cpp
  core/src/stats.cpp
)
target_include_directories(pingpose_agent_core PUBLIC core/include)
target_link_libraries(pingpose_agent_core
  PUBLIC pingpose_estimator pingpose_control pingpose_common opencv_core)

add_library(pingpose_camera STATIC camera/src/camera_sources.cpp camera/src/threaded_camera.cpp)
target_include_directories(pingpose_camera PUBLIC camera/include)
target_link_libraries(pingpose_camera
  PUBLIC pingpose_agent_core
  PRIVATE opencv_videoio opencv_imgcodecs opencv_imgproc Threads::Threads)

find_package(Boost REQUIRED)  # Asio (header-only): serial and UDP
add_library(pingpose_vehicle STATIC
  vehicle/src/autopilot_modes.cpp
  vehicle/src/mavlink_convert.cpp
  vehicle/src/mavlink_options.cpp
  vehicle/src/mavlink_transport.cpp
  vehicle/src/mavlink_vehicle.cpp
)
target_include_directories(pingpose_vehicle PUBLIC vehicle/include)
target_link_libraries(pingpose_vehicle
  PUBLIC pingpose_agent_core pingpose_mavlink
  PRIVATE Boost::boost Threads::Threads)

add_library(pingpose_agent_sim STATIC
  sim/src/sim_autopilot.cpp
  sim/src/sim_config.cpp
  sim/src/sim_world.cpp
)
target_include_directories(pingpose_agent_sim PUBLIC sim/include)
target_link_libraries(pingpose_agent_sim
  PUBLIC pingpose_agent_core pingpose_vehicle pingpose_sim pingpose_render
  PRIVATE opencv_imgproc)

add_library(pingpose_agent_config STATIC app/src/config.cpp)
target_include_directories(pingpose_agent_config PUBLIC app/include)
target_link_libraries(pingpose_agent_config
  PUBLIC pingpose_agent_core pingpose_agent_sim pingpose_protocol_codec)

add_library(pingpose_link_server STATIC
  link/src/link_server.cpp
  link/src/telemetry.cpp
)
target_include_directories(pingpose_link_server PUBLIC link/include)
target_link_libraries(pingpose_link_server
  PUBLIC pingpose_agent_config pingpose_protocol
  PRIVATE opencv_imgcodecs opencv_imgproc Threads::Threads)

# The whole agent minus its main(): the runtime and the onboard log over every part.
add_library(pingpose_agent STATIC
  app/src/onboard_log.cpp
  app/src/realtime.cpp
  app/src/runtime.cpp
)
target_link_libraries(pingpose_agent
  PUBLIC pingpose_agent_config pingpose_camera pingpose_vehicle pingpose_agent_sim
         pingpose_link_server pingpose_session
  PRIVATE Threads::Threads)

add_library(pingpose_scenarios STATIC sim/src/scenario.cpp)
target_link_libraries(pingpose_scenarios PUBLIC pingpose_agent)

add_executable(pingpose-agent app/src/main.cpp)
target_link_libraries(pingpose-agent PRIVATE pingpose_scenarios)

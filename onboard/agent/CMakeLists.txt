find_package(OpenCV REQUIRED COMPONENTS videoio)
add_library(pingpose_agent
  src/agent.cpp
  src/config.cpp
  src/link_server.cpp
  src/onboard_log.cpp
  src/runtime.cpp
  src/scenario.cpp
  src/sim_world.cpp
  src/stats.cpp
  src/telemetry.cpp
)
target_include_directories(pingpose_agent PUBLIC include)
target_link_libraries(pingpose_agent
  PUBLIC pingpose_estimator pingpose_control pingpose_sim pingpose_render pingpose_protocol pingpose_session ${OpenCV_LIBS}
  PRIVATE Threads::Threads)

add_executable(pingpose-agent src/main.cpp)
target_link_libraries(pingpose-agent PRIVATE pingpose_agent)

# pingpose-ctl: a command-line ground station (PROTOCOL.md, "pingpose-ctl").
add_executable(pingpose-ctl ctl_main.cpp)
target_link_libraries(pingpose-ctl PRIVATE pingpose_protocol pingpose_session)

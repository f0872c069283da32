# The agent <-> ground station link (PROTOCOL.md), in two libraries:
# - pingpose_protocol_codec: messages, codec, auth, fragments, JSON, validation; no Asio, so a
#   session reader or a Qt ground station links it alone;
# - pingpose_protocol: the Asio UDP link (link.cpp) on top of the codec.
# The MAVLink codec of the vehicle link, pingpose_mavlink, is in mavlink/.
find_package(Boost REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

add_subdirectory(mavlink)

add_library(pingpose_protocol_codec STATIC
  src/auth.cpp
  src/codec.cpp
  src/fragment.cpp
  src/json.cpp
  src/messages.cpp
  src/validate.cpp
)
target_include_directories(pingpose_protocol_codec PUBLIC include)
# no_asio/ makes any Asio include in the codec's sources a compile error (see its header).
target_include_directories(pingpose_protocol_codec BEFORE PRIVATE no_asio)
target_link_libraries(pingpose_protocol_codec
  PUBLIC pingpose_common
  PRIVATE PkgConfig::SODIUM)

add_library(pingpose_protocol STATIC
  src/link.cpp
)
target_link_libraries(pingpose_protocol
  PUBLIC pingpose_protocol_codec Boost::boost Threads::Threads)

# Size/rate/round-trip measurements (a quick program, not a test).
add_executable(pingpose-link-measure tools/measure_link.cpp)
target_link_libraries(pingpose-link-measure PRIVATE pingpose_protocol ${OpenCV_LIBS})

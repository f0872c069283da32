# The agent <-> ground station link (PROTOCOL.md). The codec, auth and fragment sources do
# not include Asio, so a Qt ground station can reuse them; link.cpp is the Asio layer.
find_package(Boost REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

add_library(pingpose_protocol STATIC
  src/auth.cpp
  src/codec.cpp
  src/fragment.cpp
  src/json.cpp
  src/link.cpp
  src/messages.cpp
  src/validate.cpp
)
target_include_directories(pingpose_protocol PUBLIC include)
target_link_libraries(pingpose_protocol
  PUBLIC pingpose_common Boost::boost Threads::Threads
  PRIVATE PkgConfig::SODIUM)

# Size/rate/round-trip measurements (a quick program, not a test).
add_executable(pingpose-link-measure tools/measure_link.cpp)
target_link_libraries(pingpose-link-measure PRIVATE pingpose_protocol ${OpenCV_LIBS})

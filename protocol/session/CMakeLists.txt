# Session files (docs/session-format.md): recording, reading, and the exports behind
# pingpose-export. Qt-free; the ground station and the agent link it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

add_library(pingpose_session STATIC
  src/format.cpp
  src/records.cpp
  src/writer.cpp
  src/reader.cpp
  src/synthetic.cpp
  src/text_out.cpp
  src/mcap_writer.cpp
  src/export_csv.cpp
  src/export_mcap.cpp
  src/report.cpp
)
target_include_directories(pingpose_session PUBLIC include)
target_link_libraries(pingpose_session
  PUBLIC pingpose_protocol_codec pingpose_common
  PRIVATE yaml-cpp PkgConfig::ZSTD)

add_executable(pingpose-export tools/export_main.cpp)
target_link_libraries(pingpose-export PRIVATE pingpose_session)

# Record cost and export speed (a quick program, not a test).
add_executable(pingpose-session-measure tools/measure.cpp)
target_link_libraries(pingpose-session-measure PRIVATE pingpose_session)

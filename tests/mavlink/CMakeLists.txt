# The MAVLink codec: unit tests, the conformance check against node-mavlink
# (scripts/mavlink-check, installed by its install.sh when missing) and the bounded run of the
# parser fuzzer.
pingpose_add_test(test_mavlink
  SOURCES test_codec.cpp test_conformance.cpp
  LIBS pingpose_mavlink pingpose_test_alloc)
target_compile_definitions(test_mavlink PRIVATE
  PINGPOSE_MAVLINK_CHECK_DIR="${PROJECT_SOURCE_DIR}/scripts/mavlink-check")

# The MAVLink codec: unit tests, the conformance check against node-mavlink
# (scripts/mavlink-check) and the bounded run of the parser fuzzer.
pingpose_add_test(test_mavlink
  SOURCES test_codec.cpp
  LIBS pingpose_mavlink pingpose_test_alloc)

# The MAVLink codec: unit tests, the conformance check against node-mavlink
# (scripts/mavlink-check, installed by its install.sh when missing) and the bounded run of the
# parser fuzzer.
pingpose_add_test(test_mavlink
  SOURCES test_codec.cpp test_conformance.cpp
  LIBS pingpose_mavlink pingpose_test_alloc)
target_compile_definitions(test_mavlink PRIVATE
  PINGPOSE_MAVLINK_CHECK_DIR="${PROJECT_SOURCE_DIR}/scripts/mavlink-check")

# libFuzzer on the parser, built with clang++ directly like protocol_decode_fuzzer
# (tests/protocol), a bounded run on the seeds it writes (a frame of every kind, unsigned and
# signed, a MAVLink 1 frame, all of them in one stream).
find_program(PINGPOSE_CLANGXX NAMES clang++ clang++-14)
add_test(NAME mavlink_parser_fuzzer
  COMMAND sh ${PROJECT_SOURCE_DIR}/protocol/fuzz/run_fuzzer.sh
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/fuzz 100000 mavlink_parser)
set_tests_properties(mavlink_parser_fuzzer PROPERTIES TIMEOUT 300
  ENVIRONMENT "CLANGXX=$<IF:$<BOOL:${PINGPOSE_CLANGXX}>,${PINGPOSE_CLANGXX},clang++>;PINGPOSE_FUZZ_SECONDS=20")

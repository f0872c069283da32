pingpose_add_test(test_protocol
  SOURCES test_codec.cpp test_auth.cpp test_fragment.cpp test_link.cpp test_doc.cpp
  LIBS pingpose_protocol)
target_compile_definitions(test_protocol PRIVATE
  PINGPOSE_PROTOCOL_DOC="${CMAKE_CURRENT_SOURCE_DIR}/../../protocol/PROTOCOL.md")
if(TARGET pingpose-ctl)
  target_sources(test_protocol PRIVATE test_ctl.cpp)
  pingpose_runnable(ctl_bin pingpose-ctl)
  target_compile_definitions(test_protocol PRIVATE PINGPOSE_CTL_PATH="${ctl_bin}")
  add_dependencies(test_protocol pingpose-ctl)
endif()

# libFuzzer on the decoder: built with clang++ directly (whatever compiler builds the
# rest), a bounded run on generated seeds.
find_program(PINGPOSE_CLANGXX NAMES clang++ clang++-14)
add_test(NAME protocol_decode_fuzzer
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/../../protocol/fuzz/run_fuzzer.sh
          ${CMAKE_CURRENT_SOURCE_DIR}/../.. ${CMAKE_CURRENT_BINARY_DIR}/fuzz 200000)
set_tests_properties(protocol_decode_fuzzer PROPERTIES TIMEOUT 300
  ENVIRONMENT "CLANGXX=$<IF:$<BOOL:${PINGPOSE_CLANGXX}>,${PINGPOSE_CLANGXX},clang++>")

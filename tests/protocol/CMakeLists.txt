pingpose_add_test(test_protocol
  SOURCES test_codec.cpp test_auth.cpp test_fragment.cpp test_link.cpp test_doc.cpp
  LIBS pingpose_protocol)
target_compile_definitions(test_protocol PRIVATE
  PINGPOSE_PROTOCOL_DOC="${CMAKE_CURRENT_SOURCE_DIR}/../../protocol/PROTOCOL.md")

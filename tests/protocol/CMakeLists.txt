pingpose_add_test(test_protocol
  SOURCES test_codec.cpp test_auth.cpp test_fragment.cpp test_link.cpp
  LIBS pingpose_protocol)

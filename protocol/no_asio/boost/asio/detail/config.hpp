// Build check, not a header to use: it is first on the include path of pingpose_protocol_codec
// only, and every Asio header includes <boost/asio/detail/config.hpp>, so a codec source that
// includes Asio (directly or through a header) fails to compile here.
#error \
    "pingpose_protocol_codec must not include Asio: put link code in pingpose_protocol (link.cpp)"

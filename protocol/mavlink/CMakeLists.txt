# pingpose_mavlink: the MAVLink 2 codec of the vehicle link (docs/mavlink.md): messages and
# their field lists, framing, CRC, signing. Qt- and Boost-free; OpenSSL's libcrypto for
# SHA-256 only (it uses the CPU's SHA instructions).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(pingpose_mavlink STATIC
  src/codec.cpp
)
target_include_directories(pingpose_mavlink PUBLIC include)
target_link_libraries(pingpose_mavlink PRIVATE OpenSSL::Crypto)

#include "pingpose/common/host_port.hpp"

#include <gtest/gtest.h>

namespace pingpose {
namespace {

TEST(HostPort, AcceptsHostPortAndBracketedV6) {
  EXPECT_EQ(parseHostPort("127.0.0.1:14650"), (HostPort{"127.0.0.1", 14650}));
  EXPECT_EQ(parseHostPort("vehicle.local:1"), (HostPort{"vehicle.local", 1}));
  EXPECT_EQ(parseHostPort("[::1]:99"), (HostPort{"::1", 99}));
  EXPECT_EQ(parseHostPort("[fe80::1]:65535"), (HostPort{"fe80::1", 65535}));
  EXPECT_EQ(parseHostPort("h:00080"), (HostPort{"h", 80}));
}

TEST(HostPort, PortZeroOnlyWhenAllowed) {
  EXPECT_FALSE(parseHostPort("0.0.0.0:0"));
  EXPECT_EQ(parseHostPort("0.0.0.0:0", {.allow_port_zero = true}), (HostPort{"0.0.0.0", 0}));
}

TEST(HostPort, RefusesWhatIsNotPlainDecimalPort) {
  for (const char* bad :
       {"host:1e3",    "host:+1", "host:-1",  "host: 80",  "host:80 ", " host:80", "host:65536",
        "host:100000", "host:",   "host:12a", "host:0x50", "host:8.0", ":5",       "",
        "host",        "[::1]",   "[]:5",     "[::1]5",    "[::1:5",   "::1",      "ho st:5",
        "host:80:81x"})
    EXPECT_FALSE(parseHostPort(bad)) << "'" << bad << "'";
}

TEST(HostPort, DefaultPortForAHostAlone) {
  const HostPortOptions o{.default_port = 14650};
  EXPECT_EQ(parseHostPort("vehicle", o), (HostPort{"vehicle", 14650}));
  EXPECT_EQ(parseHostPort("[::1]", o), (HostPort{"::1", 14650}));
  EXPECT_EQ(parseHostPort("::1", o), (HostPort{"::1", 14650}));
  EXPECT_EQ(parseHostPort("vehicle:7", o), (HostPort{"vehicle", 7}));
  EXPECT_FALSE(parseHostPort("vehicle:", o));
  EXPECT_FALSE(parseHostPort("", o));
}

TEST(HostPort, FormatReadsBack) {
  for (const HostPort& a : {HostPort{"10.0.0.2", 14650}, HostPort{"::1", 99}}) {
    const auto back = parseHostPort(formatHostPort(a));
    ASSERT_TRUE(back) << formatHostPort(a);
    EXPECT_EQ(*back, a);
  }
  EXPECT_EQ(formatHostPort({"::1", 99}), "[::1]:99");
}

}  // namespace
}  // namespace pingpose

#include <gtest/gtest.h>

#include <cmath>

#include "pingpose/gs/address.hpp"
#include "pingpose/gs/telemetry_store.hpp"

namespace pingpose::gs {
namespace {

protocol::StateMessage stateAt(double t_s, double x) {
  protocol::StateMessage s;
  s.time_us = static_cast<std::uint64_t>(t_s * 1e6);
  s.pose_valid = true;
  s.position_m = {x, 2 * x, 3 * x};
  s.flight_state = protocol::FlightState::kHovering;
  return s;
}

TEST(TelemetryStore, KeepsSamplesInOrderAndFindsTimes) {
  TelemetryStore store;
  for (int i = 0; i < 100; ++i) store.add(stateAt(i * 0.1, i));
  ASSERT_EQ(store.size(), 100u);
  EXPECT_DOUBLE_EQ(store.firstTime(), 0.0);
  EXPECT_NEAR(store.lastTime(), 9.9, 1e-9);
  EXPECT_FLOAT_EQ(store.value(Series::kY, 10), 20.0f);
  EXPECT_EQ(store.lowerBound(5.0), 50u);
  EXPECT_EQ(store.lowerBound(5.01), 51u);
  EXPECT_EQ(store.lowerBound(100.0), 100u);
  EXPECT_FALSE(store.hasTruth());
  EXPECT_TRUE(std::isnan(store.value(Series::kTruthX, 3)));
}

TEST(TelemetryStore, OverwritesOldestWhenFull) {
  TelemetryStore store(TelemetryStoreConfig{.capacity = 10});
  for (int i = 0; i < 25; ++i) store.add(stateAt(i, i));
  ASSERT_EQ(store.size(), 10u);
  EXPECT_DOUBLE_EQ(store.firstTime(), 15.0);
  EXPECT_DOUBLE_EQ(store.lastTime(), 24.0);
  for (std::size_t i = 0; i < store.size(); ++i)
    EXPECT_FLOAT_EQ(store.value(Series::kX, i), static_cast<float>(15 + i));
  EXPECT_EQ(store.lowerBound(20.0), 5u);
}

TEST(TelemetryStore, AgentRestartClearsTheStore) {
  TelemetryStore store;
  for (int i = 1; i <= 5; ++i) store.add(stateAt(i, i));
  store.add(stateAt(0.5, 9));
  EXPECT_EQ(store.restarts(), 1u);
  ASSERT_EQ(store.size(), 1u);
  EXPECT_FLOAT_EQ(store.value(Series::kX, 0), 9.0f);
}

TEST(TelemetryStore, InvalidPoseIsAGapNotAValue) {
  TelemetryStore store;
  auto s = stateAt(1, 1);
  s.pose_valid = false;
  store.add(s);
  EXPECT_TRUE(std::isnan(store.value(Series::kX, 0)));
  EXPECT_FLOAT_EQ(store.value(Series::kPoseValid, 0), 0.0f);
}

TEST(TelemetryStore, DecimationKeepsExtremesAndOrder) {
  TelemetryStore store;
  // 6000 samples of a sine with one spike: 100 buckets must keep the spike.
  for (int i = 0; i < 6000; ++i) {
    const double t = i / 60.0;
    store.add(stateAt(t, i == 3333 ? 50.0 : std::sin(t)));
  }
  std::vector<double> t, v;
  store.decimate(Series::kX, 0, 200, 100, t, v);
  ASSERT_LE(t.size(), 200u);
  ASSERT_GE(t.size(), 100u);
  double vmax = -1e9, vmin = 1e9;
  for (std::size_t i = 0; i < v.size(); ++i) {
    vmax = std::max(vmax, v[i]);
    vmin = std::min(vmin, v[i]);
    if (i > 0) {
      EXPECT_LE(t[i - 1], t[i]);
    }
  }
  EXPECT_DOUBLE_EQ(vmax, 50.0);
  EXPECT_NEAR(vmin, -1.0, 1e-3);
  // A short range is returned whole.
  store.decimate(Series::kX, 10, 11, 100, t, v);
  EXPECT_EQ(t.size(), 61u);
}

TEST(TelemetryStore, DecimationShowsGaps) {
  TelemetryStore store;
  for (int i = 0; i < 1000; ++i) {
    auto s = stateAt(i / 60.0, 1.0);
    s.pose_valid = !(i >= 400 && i < 600);
    store.add(s);
  }
  std::vector<double> t, v;
  store.decimate(Series::kX, 0, 100, 50, t, v);
  int nans = 0;
  for (double x : v) nans += std::isnan(x) ? 1 : 0;
  EXPECT_GT(nans, 0);
}

TEST(Address, ParsesHostAndPort) {
  auto a = parseHostPort("127.0.0.1:14650", 1);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->host, "127.0.0.1");
  EXPECT_EQ(a->port, 14650);
  a = parseHostPort(" vehicle ", 14650);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->host, "vehicle");
  EXPECT_EQ(a->port, 14650);
  a = parseHostPort("[::1]:99", 1);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->host, "::1");
  EXPECT_EQ(formatHostPort(*a), "[::1]:99");
  EXPECT_FALSE(parseHostPort("host:", 1));
  EXPECT_FALSE(parseHostPort("host:70000", 1));
  EXPECT_FALSE(parseHostPort("host:12a", 1));
  EXPECT_FALSE(parseHostPort(":5", 1));
  EXPECT_FALSE(parseHostPort("", 1));
}

}  // namespace
}  // namespace pingpose::gs

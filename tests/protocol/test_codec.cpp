#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "pingpose/protocol/bytes.hpp"
#include "pingpose/protocol/codec.hpp"
#include "pingpose/protocol/json.hpp"
#include "pingpose/protocol/validate.hpp"
#include "test_helpers.hpp"

namespace pingpose::protocol {
namespace {

std::vector<std::uint8_t> encode(const Message& m) {
  std::vector<std::uint8_t> buf(kMaxDatagramBytes);
  Header h;
  h.sender_id = 0x1234;
  h.sequence = 7;
  h.stamp_10us = 0x0000ABCDEF012345ull;
  buf.resize(encodeUnsigned(h, m, buf));
  return buf;
}

Message roundTrip(const Message& m) {
  const auto bytes = encode(m);
  EXPECT_GT(bytes.size(), 0u);
  DropReason why = DropReason::kTooLong;
  auto d = decodeUnsigned(bytes, &why);
  EXPECT_TRUE(d.has_value()) << toString(why);
  EXPECT_EQ(why, DropReason::kNone);
  EXPECT_EQ(d->header.sender_id, 0x1234);
  EXPECT_EQ(d->header.sequence, 7);
  EXPECT_EQ(d->header.stamp_10us, 0x0000ABCDEF012345ull);
  EXPECT_EQ(d->header.type, messageType(m));
  return d->message;
}

TEST(Bytes, WriterStopsAtTheEndOfItsSpanAndSaysSo) {
  std::array<std::uint8_t, 8> buf{};
  buf.fill(0xEE);
  ByteWriter w(std::span(buf.data(), 5));
  w.u32(0x04030201);
  EXPECT_TRUE(w.ok());
  w.u16(0xFFFF);  // does not fit: nothing written, ok() false for good
  EXPECT_FALSE(w.ok());
  w.u8(0x55);  // would fit, but the writer already failed
  EXPECT_EQ(w.size(), 4u);
  EXPECT_EQ(buf[4], 0xEE);  // the span's last byte: untouched by the refused u16
  EXPECT_EQ((std::array<std::uint8_t, 4>{buf[0], buf[1], buf[2], buf[3]}),
            (std::array<std::uint8_t, 4>{1, 2, 3, 4}));
  EXPECT_FALSE(w.patchU8(4, 0));  // not written yet
  EXPECT_TRUE(w.patchU8(0, 9));
  EXPECT_EQ(buf[0], 9);
}

TEST(Bytes, ReaderNeverReadsPastItsSpan) {
  const std::array<std::uint8_t, 7> bytes{1, 0, 0, 0, 0, 0, 0x7F};
  ByteReader r(std::span(bytes.data(), 6));
  EXPECT_EQ(r.u48(), 1u);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.u8(), 0u);  // past the end: 0, not bytes[6]
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.bytes(1).empty());
  ByteReader f(bytes);
  f.u8();
  EXPECT_EQ(f.f64(), 0.0);  // 8 bytes wanted, 6 left
  EXPECT_FALSE(f.ok());
  ByteReader d(bytes);
  EXPECT_EQ(d.bytes(3).size(), 3u);
  EXPECT_EQ(d.rest().size(), 4u);
  EXPECT_EQ(d.remaining(), 0u);
}

TEST(Half, RepresentableValuesAreExact) {
  for (float v : {0.0f, 1.0f, -2.5f, 0.099975586f, 65504.0f, -0.0001220703125f, 6.103515625e-05f,
                  5.9604645e-08f /* smallest subnormal */}) {
    EXPECT_EQ(halfToFloat(floatToHalf(v)), v) << v;
  }
}

TEST(Half, RoundsToNearestEvenAndSaturatesToInfinity) {
  EXPECT_EQ(floatToHalf(1.0f + 1.0f / 2048), floatToHalf(1.0f));  // halfway -> even
  EXPECT_EQ(halfToFloat(floatToHalf(1.0f + 3.0f / 2048)), 1.0f + 4.0f / 2048);
  EXPECT_TRUE(std::isinf(halfToFloat(floatToHalf(70000.0f))));
  EXPECT_TRUE(std::isinf(halfToFloat(floatToHalf(-std::numeric_limits<float>::infinity()))));
  EXPECT_TRUE(std::isnan(halfToFloat(floatToHalf(std::numeric_limits<float>::quiet_NaN()))));
  EXPECT_EQ(halfToFloat(floatToHalf(1e-9f)), 0.0f);
}

TEST(Half, RelativeErrorBelowOneThousandthOverTheNormalRange) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> e(-14, 15);
  for (int i = 0; i < 2000; ++i) {
    const float v = std::pow(2.0f, e(rng)) * ((i & 1) ? -1.0f : 1.0f);
    EXPECT_NEAR(halfToFloat(floatToHalf(v)), v, std::abs(v) * 4.9e-4f);
  }
}

TEST(StateCodec, DatagramFitsEightKilobytesPerSecondAtSixtyHertz) {
  const auto with_truth = encode(test::sampleState(true));
  EXPECT_EQ(with_truth.size() + kTagBytes, 132u);
  EXPECT_LE((with_truth.size() + kTagBytes) * 60, 8000u);
  EXPECT_EQ(encode(test::sampleState(false)).size() + kTagBytes, 120u);
}

TEST(StateCodec, RoundTripWithinQuantisation) {
  const StateMessage in = test::sampleState(true);
  const auto out = std::get<StateMessage>(roundTrip(in));
  EXPECT_EQ(out.time_us, in.time_us);
  EXPECT_EQ(out.flight_state, FlightState::kHovering);
  EXPECT_TRUE(out.pose_valid);
  EXPECT_TRUE(out.markers_valid);
  EXPECT_TRUE(out.command.motors_on);
  EXPECT_NEAR(out.confidence, in.confidence, 0.5 / 255);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(out.position_m[i], in.position_m[i], 0.0005);
    EXPECT_NEAR(out.rpy_rad[i], in.rpy_rad[i], 0.00005);
    EXPECT_NEAR(out.velocity_m_s[i], in.velocity_m_s[i], 0.0005);
    EXPECT_NEAR(out.setpoint_position_m[i], in.setpoint_position_m[i], 0.0005);
    EXPECT_NEAR(out.truth->position_m[i], in.truth->position_m[i], 0.0005);
    EXPECT_NEAR(out.truth->rpy_rad[i], in.truth->rpy_rad[i], 0.00005);
  }
  EXPECT_NEAR(out.setpoint_yaw_rad, M_PI, 0.00005);
  for (int m = 0; m < 4; ++m)
    for (int c = 0; c < 2; ++c) EXPECT_NEAR(out.markers_px[m][c], in.markers_px[m][c], 1.0 / 32);
  for (int a = 0; a < kAxisCount; ++a) {
    EXPECT_NEAR(out.pid[a].p, in.pid[a].p, std::abs(in.pid[a].p) * 1e-3 + 1e-7);
    EXPECT_NEAR(out.pid[a].output, in.pid[a].output, std::abs(in.pid[a].output) * 1e-3 + 1e-7);
  }
  EXPECT_NEAR(out.command.thrust_n, 6.38, 6.38e-3);
  EXPECT_EQ(out.timing.detect_us, 850);
  EXPECT_EQ(out.timing.total_us, 1250);
  EXPECT_FALSE(std::get<StateMessage>(roundTrip(test::sampleState(false))).truth.has_value());
}

TEST(StateCodec, NanTravelsAsNanAndLargeValuesSaturate) {
  StateMessage s = test::sampleState(false);
  s.position_m = {std::nan(""), 100.0, -100.0};
  s.timing.detect_us = 1e9;
  s.confidence = 7;
  const auto out = std::get<StateMessage>(roundTrip(s));
  EXPECT_TRUE(std::isnan(out.position_m[0]));
  EXPECT_NEAR(out.position_m[1], 32.767, 1e-9);
  EXPECT_NEAR(out.position_m[2], -32.767, 1e-9);
  EXPECT_EQ(out.timing.detect_us, 65535);
  EXPECT_EQ(out.confidence, 1.0);
}

TEST(CommandCodec, EveryKindRoundTrips) {
  SetGainsCmd gains{Axis::kThrust, 1.5, 0.25, 0.125, true, -2.0, 4.0, 1.0};
  const std::vector<CommandBody> bodies = {ArmCmd{},
                                           DisarmCmd{},
                                           TakeOffCmd{0.75},
                                           LandCmd{},
                                           HoldCmd{},
                                           SetSetpointCmd{1.5, -0.25, 0.75, 3.0},
                                           gains,
                                           GetConfigCmd{},
                                           SetThumbnailsCmd{5.0, 320, 240},
                                           SetColourThresholdsCmd{-10, 30, 0.5, 0.25},
                                           EmergencyStopCmd{},
                                           ResetCmd{},
                                           SimulatorCmd{},
                                           GetSchemaCmd{}};
  ASSERT_EQ(bodies.size(), 14u);
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    Command c{static_cast<std::uint32_t>(1000 + i), bodies[i]};
    const auto out = std::get<Command>(roundTrip(c));
    EXPECT_EQ(out.id, c.id);
    EXPECT_EQ(out.kind(), c.kind());
    EXPECT_EQ(static_cast<int>(out.kind()), static_cast<int>(i) + 1);
  }
  const auto g = std::get<SetGainsCmd>(std::get<Command>(roundTrip(Command{1, gains})).body);
  EXPECT_EQ(g.axis, Axis::kThrust);
  EXPECT_DOUBLE_EQ(g.kp, 1.5);
  EXPECT_TRUE(g.limits_given);
  EXPECT_DOUBLE_EQ(g.output_min, -2.0);
  EXPECT_DOUBLE_EQ(g.integral_limit, 1.0);
  const auto sp =
      std::get<SetSetpointCmd>(std::get<Command>(roundTrip(Command{2, bodies[5]})).body);
  EXPECT_DOUBLE_EQ(sp.y_m, -0.25);
  const auto th =
      std::get<SetThumbnailsCmd>(std::get<Command>(roundTrip(Command{3, bodies[8]})).body);
  EXPECT_EQ(th.width_px, 320);
  EXPECT_EQ(th.height_px, 240);
}

// The simulator command: its action picks the meaning of the three numbers; an action out
// of range is refused naming it.
TEST(CommandCodec, SimulatorCommandRoundTripsAndRefusesAnUnknownAction) {
  SimulatorCmd place{SimAction::kPlace, 2.5, -0.5, 1.5};
  const auto p = std::get<SimulatorCmd>(std::get<Command>(roundTrip(Command{7, place})).body);
  EXPECT_EQ(p.action, SimAction::kPlace);
  EXPECT_DOUBLE_EQ(p.x_m, 2.5);
  EXPECT_DOUBLE_EQ(p.y_m, -0.5);
  EXPECT_DOUBLE_EQ(p.yaw_rad, 1.5);
  SimulatorCmd gust;
  gust.action = SimAction::kGust;
  gust.speed_m_s = 2.0;
  gust.direction_rad = 0.5;
  gust.duration_s = 1.25;
  const auto g = std::get<SimulatorCmd>(std::get<Command>(roundTrip(Command{8, gust})).body);
  EXPECT_EQ(g.action, SimAction::kGust);
  EXPECT_DOUBLE_EQ(g.speed_m_s, 2.0);
  EXPECT_DOUBLE_EQ(g.direction_rad, 0.5);
  EXPECT_DOUBLE_EQ(g.duration_s, 1.25);
  for (SimAction a : {SimAction::kWindOn, SimAction::kWindOff}) {
    const auto w =
        std::get<SimulatorCmd>(std::get<Command>(roundTrip(Command{9, SimulatorCmd{a}})).body);
    EXPECT_EQ(w.action, a);
  }
  EXPECT_EQ((Command{1, place}.kind()), CommandKind::kSimulator);
  EXPECT_STREQ(toString(CommandKind::kSimulator), "simulator");
  EXPECT_STREQ(toString(SimAction::kWindOff), "wind_off");
}

TEST(OtherCodecs, HeartbeatEventAckFragmentRoundTrip) {
  const auto hb =
      std::get<Heartbeat>(roundTrip(Heartbeat{Role::kAgent, FlightState::kLanding, true, 987654}));
  EXPECT_EQ(hb.role, Role::kAgent);
  EXPECT_EQ(hb.flight_state, FlightState::kLanding);
  EXPECT_TRUE(hb.simulating);
  EXPECT_EQ(hb.uptime_ms, 987654u);

  const auto ev = std::get<Event>(roundTrip(Event{42, Severity::kWarning, "pose lost"}));
  EXPECT_EQ(ev.time_us, 42u);
  EXPECT_EQ(ev.severity, Severity::kWarning);
  EXPECT_EQ(ev.text, "pose lost");

  const auto ack = std::get<Ack>(roundTrip(
      Ack{77, CommandKind::kSetSetpoint, AckStatus::kRejected, "z_m outside the volume"}));
  EXPECT_EQ(ack.command_id, 77u);
  EXPECT_EQ(ack.kind, CommandKind::kSetSetpoint);
  EXPECT_EQ(ack.status, AckStatus::kRejected);
  EXPECT_EQ(ack.reason, "z_m outside the volume");

  Fragment f{ContentType::kConfig, 9, 1, 3, 1162, 2500, std::vector<std::uint8_t>(1162, 0xAA)};
  const auto fo = std::get<Fragment>(roundTrip(f));
  EXPECT_EQ(fo.transfer_id, 9);
  EXPECT_EQ(fo.index, 1);
  EXPECT_EQ(fo.count, 3);
  EXPECT_EQ(fo.offset, 1162u);
  EXPECT_EQ(fo.total_size, 2500u);
  EXPECT_EQ(fo.data, f.data);
}

TEST(OtherCodecs, LongTextIsTruncatedToFitOneDatagramWithoutSplittingUtf8) {
  std::string text;
  while (text.size() < 3000) text += "\xc3\xa9";  // é
  const auto bytes = encode(Event{1, Severity::kInfo, text});
  EXPECT_LE(bytes.size() + kTagBytes, kMaxDatagramBytes);
  const auto ev = std::get<Event>(roundTrip(Event{1, Severity::kInfo, text}));
  EXPECT_EQ(ev.text.size() % 2, 0u);
  const auto ack = std::get<Ack>(roundTrip(Ack{1, CommandKind::kArm, AckStatus::kRejected, text}));
  EXPECT_LE(ack.reason.size(), kMaxAckReasonBytes);
  EXPECT_EQ(ack.reason.size() % 2, 0u);
}

TEST(AutopilotCodec, RoundTripWithinQuantisation) {
  const AutopilotStatus a = test::sampleAutopilot();
  const auto bytes = encode(a);
  // 17 fixed bytes and four counted strings.
  EXPECT_EQ(bytes.size(), kHeaderBytes + 17 + 4 + a.autopilot.size() + a.mode.size() +
                              a.phase.size() + a.link.size());
  EXPECT_EQ(bytes[2], 0x07);
  const auto b = std::get<AutopilotStatus>(roundTrip(a));
  EXPECT_EQ(b.time_us, a.time_us);
  EXPECT_TRUE(b.connected);
  EXPECT_TRUE(b.armed);
  EXPECT_EQ(b.system_status, AutopilotSystemStatus::kActive);
  EXPECT_EQ(b.landed_state, LandedState::kInAir);
  EXPECT_EQ(b.custom_mode, 393216u);
  EXPECT_NEAR(b.battery_voltage_v, 16.2, 0.005);  // 10 mV on the wire
  EXPECT_EQ(b.battery_remaining_pct, 87);
  EXPECT_EQ(b.autopilot, "PX4");
  EXPECT_EQ(b.mode, "OFFBOARD");
  EXPECT_EQ(b.phase, "engaged");
  EXPECT_EQ(b.link, "udp-listen:0.0.0.0:14540");

  // Before the autopilot's first heartbeat: empty strings, everything unknown.
  AutopilotStatus none;
  none.link = "serial:/dev/ttyAMA0:921600";
  const auto n = std::get<AutopilotStatus>(roundTrip(none));
  EXPECT_FALSE(n.connected);
  EXPECT_FALSE(n.armed);
  EXPECT_TRUE(n.autopilot.empty());
  EXPECT_TRUE(n.mode.empty());
  EXPECT_TRUE(std::isnan(n.battery_voltage_v));
  EXPECT_TRUE(std::isnan(n.battery_remaining_pct));
  EXPECT_EQ(n.link, none.link);
}

TEST(AutopilotCodec, EachStringIsCutToItsCountWithoutSplittingUtf8) {
  std::string text;
  while (text.size() < 3000) text += "\xc3\xa9";  // é
  AutopilotStatus a = test::sampleAutopilot();
  a.autopilot = a.mode = a.phase = a.link = text;
  const auto bytes = encode(a);
  EXPECT_LE(bytes.size() + kTagBytes, kMaxDatagramBytes);
  const auto b = std::get<AutopilotStatus>(roundTrip(a));
  for (const std::string* s : {&b.autopilot, &b.mode, &b.phase, &b.link}) {
    EXPECT_EQ(s->size(), 254u);  // 255 would cut an é in half
    EXPECT_EQ(*s, text.substr(0, 254));
  }
}

TEST(AutopilotCodec, TruncatedPaddedOrOutOfRangePayloadsAreMalformed) {
  const auto bytes = encode(test::sampleAutopilot());
  DropReason why = DropReason::kNone;
  for (std::size_t n = kHeaderBytes; n < bytes.size(); ++n) {
    EXPECT_FALSE(decodeUnsigned(std::span(bytes).first(n), &why)) << "length " << n;
    EXPECT_EQ(why, DropReason::kMalformed);
  }
  auto b = bytes;
  b.push_back(0);  // a byte after the last string
  EXPECT_FALSE(decodeUnsigned(b, &why));
  EXPECT_EQ(why, DropReason::kMalformed);
  b = bytes;
  b[kHeaderBytes + 17] = 200;  // the first string's count beyond the payload
  EXPECT_FALSE(decodeUnsigned(b, &why));
  EXPECT_EQ(why, DropReason::kMalformed);
  b = bytes;
  b[kHeaderBytes + 7] = kAutopilotSystemStatusCount;  // no such MAV_STATE
  EXPECT_FALSE(decodeUnsigned(b, &why));
  EXPECT_EQ(why, DropReason::kMalformed);
  b = bytes;
  b[kHeaderBytes + 8] = kLandedStateCount;  // no such MAV_LANDED_STATE
  EXPECT_FALSE(decodeUnsigned(b, &why));
  EXPECT_EQ(why, DropReason::kMalformed);
}

TEST(AutopilotCodec, DescribeIsOneLineForTheOperator) {
  EXPECT_EQ(describe(test::sampleAutopilot()),
            "autopilot PX4 connected, mode OFFBOARD (custom_mode 393216), armed, system active, "
            "landed state in_air, battery 16.20 V 87 %, hand-over engaged, link "
            "udp-listen:0.0.0.0:14540");
  AutopilotStatus lost = test::sampleAutopilot();
  lost.connected = false;
  lost.battery_voltage_v = NAN;
  lost.battery_remaining_pct = NAN;
  EXPECT_NE(describe(lost).find("autopilot PX4 LINK LOST, mode OFFBOARD"), std::string::npos);
  EXPECT_NE(describe(lost).find("battery unknown"), std::string::npos);
  AutopilotStatus none;
  EXPECT_EQ(describe(none), "autopilot no heartbeat yet, battery unknown");
}

TEST(Decoder, EveryTruncationOfFixedLayoutsIsMalformed) {
  const std::vector<Message> messages = {test::sampleState(true), test::sampleState(false),
                                         Heartbeat{}, Command{5, SetGainsCmd{}},
                                         Command{6, TakeOffCmd{1.0}}};
  for (const auto& m : messages) {
    const auto bytes = encode(m);
    for (std::size_t n = 0; n < bytes.size(); ++n) {
      DropReason why = DropReason::kNone;
      const auto d = decodeUnsigned(std::span(bytes).first(n), &why);
      // A state without its truth block is itself valid only when the flag says so.
      EXPECT_FALSE(d.has_value()) << "length " << n << " of " << bytes.size();
      EXPECT_EQ(why, n < kHeaderBytes ? DropReason::kTooShort : DropReason::kMalformed);
    }
  }
}

TEST(Decoder, BadMagicVersionTypeAndValuesAreRefused) {
  auto bytes = encode(Heartbeat{});
  DropReason why{};
  auto b = bytes;
  b[0] ^= 0xFF;
  EXPECT_FALSE(decodeUnsigned(b, &why));
  EXPECT_EQ(why, DropReason::kBadMagic);
  b = bytes;
  b[1] = 3;
  EXPECT_FALSE(decodeUnsigned(b, &why));
  EXPECT_EQ(why, DropReason::kBadVersion);
  b = bytes;
  b[1] = kLegacyProtocolVersion;  // only session files may hold version 1
  EXPECT_FALSE(decodeUnsigned(b, &why));
  EXPECT_EQ(why, DropReason::kBadVersion);
  b = bytes;
  b[2] = 0x7F;
  EXPECT_FALSE(decodeUnsigned(b, &why));
  EXPECT_EQ(why, DropReason::kUnknownType);
  b = bytes;
  b[kHeaderBytes + 1] = 9;  // flight state out of range
  EXPECT_FALSE(decodeUnsigned(b, &why));
  EXPECT_EQ(why, DropReason::kMalformed);
  auto cmd = encode(Command{1, ArmCmd{}});
  cmd[kHeaderBytes + 4] = 99;  // unknown command kind
  EXPECT_FALSE(decodeUnsigned(cmd, &why));
  EXPECT_EQ(why, DropReason::kMalformed);
  std::vector<std::uint8_t> huge(kMaxDatagramBytes, 0);
  EXPECT_FALSE(decodeUnsigned(huge, &why));
  EXPECT_EQ(why, DropReason::kTooLong);
}

TEST(Decoder, RandomBytesNeverCrash) {
  std::mt19937 rng(11);
  std::vector<std::uint8_t> buf;
  int decoded = 0;
  for (int i = 0; i < 20000; ++i) {
    buf.resize(rng() % 200);
    for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
    if (buf.size() > 2) {
      buf[0] = kMagic;
      buf[1] = kProtocolVersion;
      buf[2] = static_cast<std::uint8_t>(std::array{1, 2, 3, 4, 0x10, 0x11}[rng() % 6]);
    }
    if (decodeUnsigned(buf)) ++decoded;
  }
  EXPECT_GT(decoded, 0);  // some random events/acks are well-formed; nothing crashed
}

TEST(CheckCommand, OutOfRangeValuesAreRejectedWithAReasonNamingTheArgument) {
  CommandBounds b;
  EXPECT_FALSE(b.validate());
  auto reason = [&](CommandBody body) { return checkCommand(Command{1, body}, b); };
  EXPECT_FALSE(reason(SetSetpointCmd{1.6, 0, 0.8, M_PI}));
  auto r = reason(SetSetpointCmd{1.6, 0, 5.0, 0});
  ASSERT_TRUE(r);
  EXPECT_NE(r->find("z_m"), std::string::npos) << *r;
  r = reason(SetSetpointCmd{std::nan(""), 0, 0.8, 0});
  ASSERT_TRUE(r);
  EXPECT_NE(r->find("NaN"), std::string::npos) << *r;
  EXPECT_TRUE(reason(TakeOffCmd{std::nan("")}));
  EXPECT_TRUE(reason(TakeOffCmd{-1}));
  EXPECT_FALSE(reason(TakeOffCmd{0.8}));
  EXPECT_TRUE(reason(SetGainsCmd{Axis::kRoll, 2000, 0, 0}));
  EXPECT_TRUE(reason(SetGainsCmd{Axis::kRoll, -1, 0, 0}));
  EXPECT_FALSE(reason(SetGainsCmd{Axis::kRoll, 1, 0.1, 0.2}));
  EXPECT_TRUE(reason(SetGainsCmd{Axis::kRoll, 1, 0.1, 0.2, true, 1, -1, 0.5}));
  EXPECT_TRUE(reason(SetGainsCmd{Axis::kRoll, 1, 0.1, 0.2, true, -1, 1, std::nan("")}));
  EXPECT_FALSE(reason(SetGainsCmd{Axis::kRoll, 1, 0.1, 0.2, true, -1, 1, 0.5}));
  EXPECT_TRUE(reason(SetThumbnailsCmd{100, 160, 120}));
  EXPECT_TRUE(reason(SetThumbnailsCmd{10, 4000, 120}));
  EXPECT_FALSE(reason(SetThumbnailsCmd{0, 160, 120}));
  EXPECT_TRUE(reason(SetColourThresholdsCmd{40, 6, 0.5, 0.2}));
  EXPECT_TRUE(reason(SetColourThresholdsCmd{6, 40, 1.5, 0.2}));
  EXPECT_FALSE(reason(SetColourThresholdsCmd{-10, 30, 0.6, 0.18}));
  EXPECT_FALSE(reason(EmergencyStopCmd{}));
}

TEST(Json, AutopilotHasItsTypeMavlinkNamesAndNullForUnknown) {
  AutopilotStatus a = test::sampleAutopilot();
  a.battery_remaining_pct = NAN;
  const std::string j = autopilotToJson(a);
  EXPECT_EQ(j.rfind("{\"type\":\"autopilot\",\"time_us\":12400000,\"connected\":true,", 0), 0u)
      << j;
  EXPECT_NE(j.find("\"system_status\":\"active\",\"landed_state\":\"in_air\""), std::string::npos)
      << j;
  EXPECT_NE(j.find("\"battery_voltage\":16.2"), std::string::npos) << j;
  EXPECT_NE(j.find("\"battery_remaining_pct\":null"), std::string::npos) << j;
  EXPECT_NE(j.find("\"mode\":\"OFFBOARD\",\"phase\":\"engaged\""), std::string::npos) << j;
  EXPECT_EQ(autopilotFieldsToJson(a), "{" + j.substr(j.find("\"time_us\"")));
}

TEST(Json, StateHasLowerCaseStateNameAndSiKeys) {
  const std::string j = stateToJson(test::sampleState(true));
  EXPECT_EQ(j.front(), '{');
  EXPECT_EQ(j.back(), '}');
  EXPECT_NE(j.find("\"state\":\"hovering\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"time_us\":12345678"), std::string::npos) << j;
  EXPECT_NE(j.find("\"position\":[1.6012,-0.0034,0.7991]"), std::string::npos) << j;
  EXPECT_NE(j.find("\"rpy\":["), std::string::npos);
  EXPECT_NE(j.find("\"truth\":{"), std::string::npos);
  EXPECT_NE(stateToJson(test::sampleState(false)).find("\"truth\":null"), std::string::npos);
  for (int i = 0; i < kFlightStateCount; ++i) {
    const auto s = static_cast<FlightState>(i);
    EXPECT_EQ(flightStateFromString(toString(s)), s);
  }
}

}  // namespace
}  // namespace pingpose::protocol

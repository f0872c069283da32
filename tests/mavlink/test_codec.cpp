// The MAVLink codec: messages round trip, framing (truncation, MAVLink 1, resync, splits),
// signing and the replay rules, known frames produced by node-mavlink, no allocation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <string>

#include "alloc_counter.hpp"
#include "pingpose/mavlink/codec.hpp"
#include "test_helpers.hpp"

namespace pingpose::mavlink {
namespace {

using test::exampleKey;
using test::filled;
using test::kTestNowUs;
using test::parseAll;
using test::Received;

std::vector<std::uint8_t> hex(std::string_view s) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i + 1 < s.size(); i += 2)
    out.push_back(static_cast<std::uint8_t>(std::stoi(std::string(s.substr(i, 2)), nullptr, 16)));
  return out;
}

void append(std::vector<std::uint8_t>& to, std::span<const std::uint8_t> bytes) {
  to.insert(to.end(), bytes.begin(), bytes.end());
}

// A MAVLink 2 frame with any id, flags and payload and a CRC that is right for crc_extra.
std::vector<std::uint8_t> rawV2(std::uint32_t id, std::uint8_t crc_extra,
                                std::span<const std::uint8_t> payload, std::uint8_t incompat = 0,
                                std::uint8_t seq = 0) {
  std::vector<std::uint8_t> f = {kMagicV2,
                                 static_cast<std::uint8_t>(payload.size()),
                                 incompat,
                                 0,
                                 seq,
                                 1,
                                 1,
                                 static_cast<std::uint8_t>(id),
                                 static_cast<std::uint8_t>(id >> 8),
                                 static_cast<std::uint8_t>(id >> 16)};
  append(f, payload);
  const std::uint16_t crc =
      crcAccumulate(crc_extra, crcAccumulate(std::span(f).subspan(1), kCrcInit));
  f.push_back(static_cast<std::uint8_t>(crc));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  return f;
}

// A MAVLink 1 frame: the base fields only, one-byte id.
template <class Msg>
std::vector<std::uint8_t> v1Frame(const Msg& m, std::uint8_t seq, std::uint8_t sys,
                                  std::uint8_t comp) {
  std::array<std::uint8_t, kMaxPayloadBytes> payload{};
  encodePayload(m, payload);
  const std::size_t len = kLayout<Msg>.min_length;
  std::vector<std::uint8_t> f = {kMagicV1, static_cast<std::uint8_t>(len),     seq, sys,
                                 comp,     static_cast<std::uint8_t>(Msg::kId)};
  append(f, std::span(payload).first(len));
  const std::uint16_t crc =
      crcAccumulate(Msg::kCrcExtra, crcAccumulate(std::span(f).subspan(1), kCrcInit));
  f.push_back(static_cast<std::uint8_t>(crc));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  return f;
}

// Recomputes the CRC of a MAVLink 2 frame in place (after a test altered it).
void fixCrc(std::vector<std::uint8_t>& f, std::uint8_t crc_extra) {
  const std::size_t body = kHeaderBytesV2 + f[1];
  const std::uint16_t crc =
      crcAccumulate(crc_extra, crcAccumulate(std::span(f).subspan(1, body - 1), kCrcInit));
  f[body] = static_cast<std::uint8_t>(crc);
  f[body + 1] = static_cast<std::uint8_t>(crc >> 8);
}

template <class Msg>
std::vector<std::uint8_t> encodeOne(const Msg& m, std::optional<SigningKey> key = std::nullopt,
                                    std::uint64_t now = kTestNowUs, std::uint8_t link_id = 0) {
  Encoder e(1, MAV_COMP_ID_ONBOARD_COMPUTER);
  e.setSigning(key, link_id);
  std::vector<std::uint8_t> out;
  e.encode(m, now, &out);
  return out;
}

// --- CRC ---

TEST(MavlinkCrc, IsCrc16Mcrf4xxAndTheFastPathAgrees) {
  static_assert(crcAccumulate(std::string_view("123456789"), kCrcInit) == 0x6F91);
  const std::string check = "123456789";
  const std::vector<std::uint8_t> bytes(check.begin(), check.end());
  EXPECT_EQ(crcAccumulateFast(bytes, kCrcInit), 0x6F91);
  std::mt19937 rng(1);
  for (std::size_t n = 0; n < 300; ++n) {
    std::vector<std::uint8_t> b(n);
    for (auto& x : b) x = static_cast<std::uint8_t>(rng());
    const auto start = static_cast<std::uint16_t>(rng());
    ASSERT_EQ(crcAccumulateFast(b, start), crcAccumulate(std::span<const std::uint8_t>(b), start))
        << n;
  }
}

// --- Messages ---

TEST(MavlinkMessages, EveryMessageRoundTripsWithEveryFieldNonZeroUnsignedAndSigned) {
  int kinds = 0;
  forEachMessageType([&]<class Msg>(std::type_identity<Msg>) {
    SCOPED_TRACE(Msg::kName);
    ++kinds;
    const Msg m = filled<Msg>(static_cast<std::uint64_t>(Msg::kId) + 1);
    for (const bool sign : {false, true}) {
      Encoder e(7, 191);
      if (sign) e.setSigning(exampleKey(), 3);
      std::vector<std::uint8_t> bytes;
      e.encode(m, kTestNowUs, &bytes);
      Parser p;
      if (sign) p.setSigning(exampleKey());
      const auto got = parseAll(p, bytes);
      ASSERT_EQ(got.size(), 1u);
      const Packet& pk = got[0].packet;
      EXPECT_EQ(pk.version, 2);
      EXPECT_EQ(pk.msg_id, Msg::kId);
      EXPECT_EQ(pk.system_id, 7);
      EXPECT_EQ(pk.component_id, 191);
      EXPECT_EQ(pk.is_signed, sign);
      EXPECT_EQ(pk.incompat_flags, sign ? kIncompatSigned : 0);
      EXPECT_EQ(got[0].payload.size(), kLayout<Msg>.length);
      const auto back = test::decodeAs<Msg>(got[0]);
      ASSERT_TRUE(back.has_value());
      EXPECT_TRUE(*back == m);
      EXPECT_EQ(p.stats().frames_ok, 1u);
      EXPECT_EQ(p.stats().bytes_dropped, 0u);
    }
  });
  EXPECT_EQ(kinds, 19);
}

// Each field alone: a field the codec skipped or two fields sharing bytes would not survive.
TEST(MavlinkMessages, EachFieldAloneReachesTheWire) {
  forEachMessageType([&]<class Msg>(std::type_identity<Msg>) {
    SCOPED_TRACE(Msg::kName);
    Msg zero{};
    if constexpr (std::is_same_v<Msg, Heartbeat>) zero.mavlink_version = 0;
    test::SetOneField count{-1};
    Msg::visitFields(count, zero);
    ASSERT_GT(count.at, 0);
    for (int i = 0; i < count.at; ++i) {
      Msg one = zero;
      test::SetOneField set{i};
      Msg::visitFields(set, one);
      ASSERT_FALSE(one == zero) << "field " << i;
      Parser p;
      const auto got = parseAll(p, encodeOne(one));
      ASSERT_EQ(got.size(), 1u) << "field " << i;
      EXPECT_TRUE(*test::decodeAs<Msg>(got[0]) == one) << "field " << i;
    }
  });
}

TEST(MavlinkMessages, DecodeOfAnotherIdIsNullopt) {
  Parser p;
  const auto got = parseAll(p, encodeOne(filled<Attitude>(1)));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(test::decodeAs<Attitude>(got[0]).has_value());
  EXPECT_FALSE(test::decodeAs<AttitudeQuaternion>(got[0]).has_value());
  EXPECT_FALSE(test::decodeAs<Heartbeat>(got[0]).has_value());
}

TEST(MavlinkMessages, DefaultsAreZeroButTheHeartbeatsMavlinkVersion) {
  EXPECT_EQ(Heartbeat{}.mavlink_version, 3);
  EXPECT_EQ(Heartbeat{}.custom_mode, 0u);
  EXPECT_EQ(Odometry{}.pose_covariance[20], 0.0f);
  EXPECT_EQ(Statustext{}.text[0], '\0');
  EXPECT_EQ(std::string(Heartbeat::kName), "HEARTBEAT");
  EXPECT_EQ(findMessage(331)->length, 233);
  EXPECT_EQ(findMessage(331)->crc_extra, 91);
  EXPECT_EQ(findMessage(3), nullptr);
  EXPECT_EQ(findMessage(0x7FFFFF), nullptr);
  // Members are declared in the XML's order, so designated initialisers follow the spec.
  constexpr SetAttitudeTarget sat{.time_boot_ms = 1,
                                  .target_system = 1,
                                  .target_component = MAV_COMP_ID_AUTOPILOT1,
                                  .type_mask = ATTITUDE_TARGET_TYPEMASK_BODY_ROLL_RATE_IGNORE,
                                  .q = {1, 0, 0, 0},
                                  .thrust = 0.5f};
  static_assert(sat.thrust_body[2] == 0 && sat.body_yaw_rate == 0);
  constexpr Odometry odo{.time_usec = 1, .frame_id = MAV_FRAME_LOCAL_FRD, .x = 1, .quality = 100};
  static_assert(odo.child_frame_id == 0 && odo.x == 1);
}

// --- Known frames (produced with node-mavlink 2.3.0, scripts/mavlink-check) ---

TEST(MavlinkFraming, KnownFramesFromNodeMavlinkByteExact) {
  Heartbeat hb;
  hb.type = MAV_TYPE_QUADROTOR;
  hb.autopilot = MAV_AUTOPILOT_PX4;
  hb.base_mode = MAV_MODE_FLAG_SAFETY_ARMED | MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
  hb.custom_mode = 0x06040000;
  hb.system_status = MAV_STATE_ACTIVE;
  {
    Encoder e(1, 1);
    std::vector<std::uint8_t> scratch;
    for (int i = 0; i < 7; ++i) e.encode(hb, 0, &scratch);
    std::vector<std::uint8_t> out;
    e.encode(hb, 0, &out);
    EXPECT_EQ(out, hex("fd09000007010100000000000406020c8104033370"));
  }
  {
    Heartbeat gcs;
    gcs.type = MAV_TYPE_GCS;
    gcs.autopilot = MAV_AUTOPILOT_INVALID;
    gcs.mavlink_version = 0;
    Encoder e(255, 190);
    std::vector<std::uint8_t> out;
    e.encode(gcs, 0, &out);
    EXPECT_EQ(out, hex("fd06000000ffbe0000000000000006083861"));  // 3 zero bytes truncated
  }
  {
    CommandAck ack;
    ack.command = MAV_CMD_COMPONENT_ARM_DISARM;
    ack.result = MAV_RESULT_ACCEPTED;
    Encoder e(1, 1);
    std::vector<std::uint8_t> out;
    for (int i = 0; i <= 42; ++i) {
      out.clear();
      e.encode(ack, 0, &out);
    }
    EXPECT_EQ(out, hex("fd0200002a01014d00009001a94b"));
  }
  {
    SetAttitudeTarget sat;
    sat.time_boot_ms = 123456;
    sat.q = {1, 0, 0, 0};
    sat.body_roll_rate = 0.5f;
    sat.body_pitch_rate = -0.25f;
    sat.body_yaw_rate = 0.125f;
    sat.thrust = 0.6f;
    sat.target_system = 1;
    sat.target_component = 1;
    Encoder e(42, 191);
    e.setSigning(exampleKey(), 5);
    std::vector<std::uint8_t> out;
    for (int i = 0; i <= 3; ++i) {
      out.clear();
      e.encode(sat, kSigningEpochUnixUs + 0x123456789aull * 10 - 30 + 10 * i, &out);
    }
    EXPECT_EQ(e.lastSignatureTimestamp(), 0x123456789aull);
    EXPECT_EQ(out, hex("fd260100032abf52000040e201000000803f0000000000000000000000000000003f0000"
                       "80be0000003e9a99193f010185f8059a785634120063e2d56ce114"));
    Parser p;
    p.setSigning(exampleKey());
    const auto got = parseAll(p, out, kSigningEpochUnixUs + 0x123456789aull * 10);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0].packet.link_id, 5);
    EXPECT_EQ(got[0].packet.signature_timestamp, 0x123456789aull);
    EXPECT_TRUE(*test::decodeAs<SetAttitudeTarget>(got[0]) == sat);
  }
}

TEST(MavlinkFraming, TruncatedPayloadIsShorterOnTheWireAndZeroExtendedOnReceive) {
  Heartbeat full;
  full.type = MAV_TYPE_QUADROTOR;
  Heartbeat trailing_zero = full;
  trailing_zero.mavlink_version = 0;  // type, then 3 zero bytes
  const auto a = encodeOne(full);
  const auto b = encodeOne(trailing_zero);
  EXPECT_EQ(a.size(), kHeaderBytesV2 + 9 + kCrcBytes);
  EXPECT_EQ(b.size(), kHeaderBytesV2 + 5 + kCrcBytes);
  EXPECT_EQ(b[1], 5);
  Parser p;
  const auto got = parseAll(p, b);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].payload.size(), 9u);
  EXPECT_TRUE(*test::decodeAs<Heartbeat>(got[0]) == trailing_zero);

  // All zero: one byte kept.
  Heartbeat zero;
  zero.mavlink_version = 0;
  const auto z = encodeOne(zero);
  EXPECT_EQ(z[1], 1);
  EXPECT_TRUE(*test::decodeAs<Heartbeat>(parseAll(p, z).at(0)) == zero);

  // Zero extensions are cut like any trailing zeros: SYS_STATUS without them is 31 bytes.
  SysStatus s = filled<SysStatus>(2);
  s.onboard_control_sensors_present_extended = 0;
  s.onboard_control_sensors_enabled_extended = 0;
  s.onboard_control_sensors_health_extended = 0;
  const auto f = encodeOne(s);
  EXPECT_EQ(f[1], 31);
  const auto back = parseAll(p, f);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].payload.size(), 43u);
  EXPECT_TRUE(*test::decodeAs<SysStatus>(back[0]) == s);
}

TEST(MavlinkFraming, MavlinkOneFramesDecode) {
  // node-mavlink's MAVLink 1 heartbeat (the same one as above).
  Parser p;
  auto got = parseAll(p, hex("fe090701010000000406020c8104036d71"));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].packet.version, 1);
  EXPECT_EQ(got[0].packet.seq, 7);
  const auto hb = test::decodeAs<Heartbeat>(got[0]);
  ASSERT_TRUE(hb.has_value());
  EXPECT_EQ(hb->custom_mode, 0x06040000u);
  EXPECT_EQ(hb->autopilot, MAV_AUTOPILOT_PX4);

  // One with base fields only of a message that has extensions: those read as zero.
  AttitudeQuaternion q = filled<AttitudeQuaternion>(3);
  auto frame = v1Frame(q, 200, 1, 1);
  got = parseAll(p, frame);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].packet.version, 1);
  EXPECT_EQ(got[0].payload.size(), 48u);
  q.repr_offset_q = {};
  EXPECT_TRUE(*test::decodeAs<AttitudeQuaternion>(got[0]) == q);

  frame[8] ^= 0x10;  // a payload bit: CRC error
  EXPECT_TRUE(parseAll(p, frame).empty());
  EXPECT_EQ(p.stats().crc_errors, 1u);
}

// A stream of good frames of several kinds, one signed.
std::vector<std::vector<std::uint8_t>> sampleFrames() {
  std::vector<std::vector<std::uint8_t>> frames;
  Encoder e(1, 1);
  Encoder s(1, 1);
  s.setSigning(exampleKey(), 2);
  auto add = [&](Encoder& enc, const auto& m) {
    std::vector<std::uint8_t> f;
    enc.encode(m, kTestNowUs, &f);
    frames.push_back(f);
  };
  add(e, filled<Heartbeat>(1));
  add(e, filled<Attitude>(2));
  add(s, filled<SetAttitudeTarget>(3));
  add(e, filled<Statustext>(4));
  frames.push_back(v1Frame(filled<LocalPositionNed>(5), 9, 1, 1));
  add(e, filled<Odometry>(6));
  return frames;
}

std::vector<std::uint8_t> concat(const std::vector<std::vector<std::uint8_t>>& frames) {
  std::vector<std::uint8_t> all;
  for (const auto& f : frames) append(all, f);
  return all;
}

// The received frames as (msg id, payload) for comparisons.
std::vector<std::pair<std::uint32_t, std::vector<std::uint8_t>>> summary(
    const std::vector<Received>& r) {
  std::vector<std::pair<std::uint32_t, std::vector<std::uint8_t>>> s;
  for (const auto& x : r) s.emplace_back(x.packet.msg_id, x.payload);
  return s;
}

TEST(MavlinkFraming, FramesSplitAcrossFeedsAtEveryBytePosition) {
  const auto frames = sampleFrames();
  const auto all = concat(frames);
  Parser whole;
  whole.setSigning(exampleKey(), false);
  const auto expected = summary(parseAll(whole, all));
  ASSERT_EQ(expected.size(), frames.size());

  for (std::size_t cut = 0; cut <= all.size(); ++cut) {
    Parser p;
    p.setSigning(exampleKey(), false);
    auto got = parseAll(p, std::span(all).first(cut));
    for (auto& r : parseAll(p, std::span(all).subspan(cut))) got.push_back(std::move(r));
    ASSERT_EQ(summary(got), expected) << "cut at " << cut;
    EXPECT_EQ(p.stats().bytes_dropped, 0u);
    EXPECT_EQ(p.pendingBytes(), 0u);
  }
  // Two cuts, through the first three frames (every pair of positions).
  const std::size_t n = frames[0].size() + frames[1].size() + frames[2].size();
  for (std::size_t a = 0; a <= n; ++a) {
    for (std::size_t b = a; b <= n; ++b) {
      Parser p;
      p.setSigning(exampleKey(), false);
      auto got = parseAll(p, std::span(all).first(a));
      for (auto& r : parseAll(p, std::span(all).subspan(a, b - a))) got.push_back(std::move(r));
      for (auto& r : parseAll(p, std::span(all).subspan(b))) got.push_back(std::move(r));
      ASSERT_EQ(summary(got), expected) << "cuts at " << a << ", " << b;
    }
  }
  // One byte at a time.
  Parser p;
  p.setSigning(exampleKey(), false);
  std::vector<Received> got;
  for (const std::uint8_t b : all)
    for (auto& r : parseAll(p, std::span(&b, 1))) got.push_back(std::move(r));
  EXPECT_EQ(summary(got), expected);
}

TEST(MavlinkFraming, GarbageWithoutMagicBytesIsSkippedAndCounted) {
  const auto frames = sampleFrames();
  std::mt19937 rng(11);
  std::vector<std::uint8_t> stream;
  std::size_t garbage = 0;
  for (const auto& f : frames) {
    const int n = static_cast<int>(rng() % 40);
    for (int i = 0; i < n; ++i) {
      auto b = static_cast<std::uint8_t>(rng());
      if (b == kMagicV1 || b == kMagicV2) b = 0x55;
      stream.push_back(b);
      ++garbage;
    }
    append(stream, f);
  }
  Parser p;
  p.setSigning(exampleKey(), false);
  Parser ref;
  EXPECT_EQ(summary(parseAll(p, stream)), summary(parseAll(ref, concat(frames))));
  EXPECT_EQ(p.stats().frames_ok, frames.size());
  EXPECT_EQ(p.stats().bytes_dropped, garbage);
}

// Random bytes, magic bytes included: nothing that is not one of the real frames comes out,
// and the accounting adds up.
TEST(MavlinkFraming, RandomGarbageNeverProducesAPacket) {
  std::mt19937 rng(3);
  for (int round = 0; round < 200; ++round) {
    std::vector<std::uint8_t> junk(1 + rng() % 600);
    for (auto& b : junk) {
      b = static_cast<std::uint8_t>(rng());
      if (rng() % 8 == 0) b = rng() % 2 ? kMagicV1 : kMagicV2;
    }
    Parser p;
    const auto got = parseAll(p, junk);
    EXPECT_TRUE(got.empty()) << "round " << round;
    EXPECT_EQ(p.stats().bytes_dropped + p.pendingBytes(), junk.size());
  }
}

// A cut frame may claim more bytes than the stream has left; the flush frames after the
// real ones resolve it.
TEST(MavlinkFraming, TruncatedFrameIsDroppedAndTheNextFrameArrives) {
  const auto frames = sampleFrames();
  const auto flush = concat(frames);
  for (std::size_t k = 0; k + 1 < frames.size(); ++k) {
    std::vector<std::uint8_t> rest;
    for (std::size_t j = k + 1; j < frames.size(); ++j) append(rest, frames[j]);
    append(rest, flush);
    Parser ref;
    ref.setSigning(exampleKey(), false);
    const auto expected = summary(parseAll(ref, rest));
    const auto& cut_frame = frames[k];
    for (std::size_t cut = 1; cut < cut_frame.size(); ++cut) {
      std::vector<std::uint8_t> stream(cut_frame.begin(), cut_frame.begin() + cut);
      append(stream, rest);
      Parser p;
      p.setSigning(exampleKey(), false);
      ASSERT_EQ(summary(parseAll(p, stream)), expected) << "frame " << k << " cut at " << cut;
    }
  }
}

// One UDP datagram per feed: a frame cut at the end of one datagram would take the next
// datagram's bytes as its own; discardPending() at the datagram's end keeps the next one whole.
TEST(MavlinkFraming, DiscardPendingAtADatagramsEndKeepsTheNextDatagramWhole) {
  Heartbeat hb;
  hb.type = 2;
  hb.custom_mode = 7;
  const auto whole = encodeOne(hb);
  const std::vector<std::uint8_t> cut(whole.begin(), whole.begin() + 5);
  Parser p;
  int heard = 0;
  p.feed(cut, kTestNowUs, [&](const Packet&) { ++heard; });
  EXPECT_EQ(p.pendingBytes(), cut.size());
  p.discardPending();
  EXPECT_EQ(p.pendingBytes(), 0u);
  EXPECT_EQ(p.stats().bytes_dropped, cut.size());
  p.feed(whole, kTestNowUs, [&](const Packet& pk) { heard += decode<Heartbeat>(pk) ? 1 : 0; });
  EXPECT_EQ(heard, 1);
}

// Every single-bit error, in an unsigned and in a signed frame: no packet from it, and the
// frames after it arrive (the first one may be held back only by a length byte that now
// claims more bytes than the stream has, so several follow).
TEST(MavlinkFraming, BitFlippedFramesNeverProduceAPacketAndResync) {
  const auto frames = sampleFrames();
  std::vector<std::uint8_t> tail;
  for (int i = 0; i < 3; ++i) append(tail, concat(frames));
  Parser ref;
  ref.setSigning(exampleKey(), false);
  const auto expected = summary(parseAll(ref, tail));
  for (const std::size_t k : {std::size_t{1}, std::size_t{2}, std::size_t{4}, std::size_t{5}}) {
    const auto& good = frames[k];
    for (std::size_t bit = 0; bit < good.size() * 8; ++bit) {
      auto bad = good;
      bad[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
      std::vector<std::uint8_t> stream = bad;
      append(stream, tail);
      Parser p;
      p.setSigning(exampleKey(), false);
      const auto got = summary(parseAll(p, stream));
      ASSERT_EQ(got, expected) << "frame " << k << " bit " << bit;
    }
  }
}

TEST(MavlinkFraming, UnknownIdsAreDroppedWholeAndCounted) {
  const std::vector<std::uint8_t> payload = {1, 2, 3, 0xFD, 0x00, 0x00, 4};
  auto stream = rawV2(9999, 0, payload);
  const std::size_t unknown_bytes = stream.size();
  const auto good = encodeOne(filled<Attitude>(1));
  Parser p;
  // Its end waits for the next header.
  EXPECT_TRUE(parseAll(p, stream).empty());
  EXPECT_EQ(p.pendingBytes(), unknown_bytes);
  EXPECT_EQ(p.stats().unknown_ids, 0u);
  const auto got = parseAll(p, good);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].packet.msg_id, Attitude::kId);
  EXPECT_EQ(p.stats().unknown_ids, 1u);  // the false start inside it was not scanned
  EXPECT_EQ(p.stats().crc_errors, 0u);
  EXPECT_EQ(p.stats().incompat_rejected, 0u);
  EXPECT_EQ(p.stats().bytes_dropped, unknown_bytes);
}

// Not followed by a frame: a false start, rescanned from the next byte, so the frame that
// starts inside it arrives.
TEST(MavlinkFraming, UnknownIdNotFollowedByAFrameIsAFalseStart) {
  const auto good = encodeOne(filled<Attitude>(1));
  std::vector<std::uint8_t> stream = {kMagicV2, 20, 0, 0, 0, 1, 1, 0x0F, 0x27, 0};
  append(stream, good);
  append(stream, std::vector<std::uint8_t>(20, 0x11));
  Parser p;
  const auto got = parseAll(p, stream);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].packet.msg_id, Attitude::kId);
  EXPECT_EQ(p.stats().unknown_ids, 1u);

  // MAVLink 1: always a false start.
  Parser p1;
  std::vector<std::uint8_t> v1 = {kMagicV1, 3, 0, 1, 1, 200, 0, 0, 0, 0, 0};
  append(v1, good);
  EXPECT_EQ(parseAll(p1, v1).size(), 1u);
  EXPECT_EQ(p1.stats().unknown_ids, 1u);
}

TEST(MavlinkFraming, UnknownIncompatFlagsAreDroppedAndCounted) {
  std::array<std::uint8_t, kMaxPayloadBytes> payload{};
  const std::size_t n = encodePayload(filled<Heartbeat>(1), payload);
  auto stream = rawV2(Heartbeat::kId, Heartbeat::kCrcExtra, std::span(payload).first(n), 0x02);
  append(stream, encodeOne(filled<Attitude>(1)));
  Parser p;
  const auto got = parseAll(p, stream);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].packet.msg_id, Attitude::kId);
  EXPECT_GE(p.stats().incompat_rejected, 1u);  // and any false start inside the frame
  EXPECT_EQ(p.stats().frames_ok, 1u);
}

TEST(MavlinkFraming, LongerPayloadThanKnownIsAcceptedWithItsExtraBytes) {
  std::array<std::uint8_t, kMaxPayloadBytes> payload{};
  const std::size_t n = encodePayload(filled<ExtendedSysState>(1), payload);
  payload[n] = 0x77;  // a field of a newer definition
  Parser p;
  const auto got = parseAll(p, rawV2(ExtendedSysState::kId, ExtendedSysState::kCrcExtra,
                                     std::span(payload).first(n + 1)));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].payload.size(), n + 1);
  EXPECT_TRUE(*test::decodeAs<ExtendedSysState>(got[0]) == filled<ExtendedSysState>(1));
}

TEST(MavlinkFraming, SeqIncrementsPerFrameAndWraps) {
  Encoder e(1, 1);
  std::vector<std::uint8_t> all;
  for (int i = 0; i < 300; ++i) e.encode(Heartbeat{}, 0, &all);
  Parser p;
  const auto got = parseAll(p, all);
  ASSERT_EQ(got.size(), 300u);
  for (int i = 0; i < 300; ++i) EXPECT_EQ(got[i].packet.seq, i % 256);
}

TEST(MavlinkFraming, DroppedAndAcceptedBytesAddUpToTheStream) {
  const auto frames = sampleFrames();
  std::mt19937 rng(5);
  std::vector<std::uint8_t> stream;
  std::size_t good_bytes = 0;
  for (const auto& f : frames) {
    for (int i = 0; i < 30; ++i) stream.push_back(static_cast<std::uint8_t>(rng()));
    auto bad = f;
    bad[bad.size() / 2] ^= 0x01;
    append(stream, bad);
    append(stream, f);
    good_bytes += f.size();
  }
  Parser p;
  p.setSigning(exampleKey(), false);
  const auto got = parseAll(p, stream);
  EXPECT_EQ(got.size(), frames.size());
  EXPECT_EQ(p.stats().bytes_dropped + good_bytes + p.pendingBytes(), stream.size());
}

// --- Signing ---

TEST(MavlinkKey, ParsesSixtyFourHexCharacters) {
  const auto k =
      parseSigningKeyHex("000102030405060708090a0b0c0d0e0f101112131415161718191A1B1C1D1E1F");
  ASSERT_TRUE(k.has_value());
  EXPECT_EQ(k->secret, exampleKey().secret);
  EXPECT_FALSE(parseSigningKeyHex("").has_value());
  EXPECT_FALSE(parseSigningKeyHex("00").has_value());
  EXPECT_FALSE(parseSigningKeyHex(std::string(63, 'a')).has_value());
  EXPECT_FALSE(parseSigningKeyHex(std::string(65, 'a')).has_value());
  EXPECT_FALSE(parseSigningKeyHex(std::string(62, 'a') + "0g").has_value());
  EXPECT_FALSE(parseSigningKeyHex(std::string(62, 'a') + " 0").has_value());
}

TEST(MavlinkSigning, GoodSignatureIsAccepted) {
  const auto f = encodeOne(filled<Odometry>(1), exampleKey(), kTestNowUs, 9);
  EXPECT_EQ(f.size(), kHeaderBytesV2 + 233 + kCrcBytes + kSignatureBytes);
  Parser p;
  p.setSigning(exampleKey());
  const auto got = parseAll(p, f);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0].packet.is_signed);
  EXPECT_EQ(got[0].packet.link_id, 9);
  EXPECT_EQ(got[0].packet.signature_timestamp, signingTimestamp(kTestNowUs));
  EXPECT_TRUE(*test::decodeAs<Odometry>(got[0]) == filled<Odometry>(1));
}

TEST(MavlinkSigning, WrongKeyIsRejected) {
  auto other = exampleKey();
  other.secret[31] ^= 1;
  Parser p;
  p.setSigning(other);
  EXPECT_TRUE(parseAll(p, encodeOne(filled<Heartbeat>(1), exampleKey())).empty());
  EXPECT_EQ(p.stats().bad_signatures, 1u);
  EXPECT_EQ(p.stats().frames_ok, 0u);
}

TEST(MavlinkSigning, AnyAlteredByteIsRejected) {
  const auto good = encodeOne(filled<SetAttitudeTarget>(1), exampleKey());
  const std::size_t body = kHeaderBytesV2 + good[1];
  for (std::size_t i = 1; i < good.size(); ++i) {
    if (i == 1 || i == 2) continue;  // length and flags change the framing
    auto bad = good;
    bad[i] ^= 0x20;
    // Past the header and before the CRC a fresh CRC gets the frame to the signature check.
    if (i >= kHeaderBytesV2 && i < body) fixCrc(bad, SetAttitudeTarget::kCrcExtra);
    Parser p;
    p.setSigning(exampleKey());
    EXPECT_TRUE(parseAll(p, bad).empty()) << "byte " << i;
    if ((i >= kHeaderBytesV2 && i < body) || i >= body + kCrcBytes) {
      EXPECT_EQ(p.stats().bad_signatures, 1u) << "byte " << i;
    }
  }
}

TEST(MavlinkSigning, ReplayedTimestampIsRejected) {
  const auto f = encodeOne(filled<Heartbeat>(1), exampleKey());
  Parser p;
  p.setSigning(exampleKey());
  EXPECT_EQ(parseAll(p, f).size(), 1u);
  EXPECT_TRUE(parseAll(p, f).empty());
  EXPECT_EQ(p.stats().replayed, 1u);
}

// Signed frames of one stream from an encoder at the given signing timestamps.
std::vector<std::uint8_t> signedAt(std::uint8_t sys, std::uint8_t link, std::uint64_t ts) {
  Encoder e(sys, 1);
  e.setSigning(exampleKey(), link);
  std::vector<std::uint8_t> out;
  e.encode(Heartbeat{}, kSigningEpochUnixUs + ts * 10, &out);
  return out;
}

TEST(MavlinkSigning, TimestampsMustIncreasePerStream) {
  const std::uint64_t now = signingTimestamp(kTestNowUs);
  Parser p;
  p.setSigning(exampleKey());
  auto accepted = [&](std::uint8_t sys, std::uint8_t link, std::uint64_t ts) {
    return parseAll(p, signedAt(sys, link, ts)).size() == 1;
  };
  EXPECT_TRUE(accepted(1, 0, now + 1000));
  EXPECT_FALSE(accepted(1, 0, now + 1000));  // equal: not greater
  EXPECT_FALSE(accepted(1, 0, now + 999));
  EXPECT_TRUE(accepted(1, 1, now + 500));  // another link: its own stream
  EXPECT_TRUE(accepted(2, 0, now + 400));  // another system
  EXPECT_TRUE(accepted(1, 0, now + 1001));
  EXPECT_FALSE(accepted(1, 1, now + 500));
  EXPECT_TRUE(accepted(1, 1, now + 501));
  EXPECT_EQ(p.stats().replayed, 3u);
  EXPECT_EQ(p.stats().frames_ok, 5u);
}

TEST(MavlinkSigning, NewStreamMoreThanAMinuteBehindIsRejected) {
  const std::uint64_t now = signingTimestamp(kTestNowUs);
  Parser p;
  p.setSigning(exampleKey());
  EXPECT_TRUE(parseAll(p, signedAt(1, 0, now - kNewStreamWindow + 1)).size() == 1);
  EXPECT_TRUE(parseAll(p, signedAt(2, 0, now - kNewStreamWindow)).size() == 1);
  EXPECT_TRUE(parseAll(p, signedAt(3, 0, now - kNewStreamWindow - 1)).empty());
  EXPECT_TRUE(parseAll(p, signedAt(4, 0, now + 360000000)).size() == 1);  // ahead: fine
  EXPECT_EQ(p.stats().replayed, 1u);
}

TEST(MavlinkSigning, LocalTimestampIsTheLatestOfTheClockAndAcceptedTimestamps) {
  const std::uint64_t clock = signingTimestamp(kTestNowUs);
  Parser p;
  p.setSigning(exampleKey());
  // Stream 1 runs 10 minutes ahead of the local clock.
  ASSERT_EQ(parseAll(p, signedAt(1, 0, clock + 10 * 60 * 100000)).size(), 1u);
  // A new stream at the local clock is now 10 minutes behind the local timestamp.
  EXPECT_TRUE(parseAll(p, signedAt(2, 0, clock)).empty());
  EXPECT_EQ(parseAll(p, signedAt(3, 0, clock + 9 * 60 * 100000 + 1)).size(), 1u);
  EXPECT_EQ(p.stats().replayed, 1u);
}

TEST(MavlinkSigning, UnsignedFramesAreRejectedWhenRequired) {
  const auto v2 = encodeOne(filled<Heartbeat>(1));
  const auto v1 = v1Frame(filled<Heartbeat>(1), 0, 1, 1);
  Parser p;
  p.setSigning(exampleKey());
  EXPECT_TRUE(parseAll(p, v2).empty());
  EXPECT_TRUE(parseAll(p, v1).empty());
  EXPECT_EQ(p.stats().unsigned_rejected, 2u);
  EXPECT_EQ(parseAll(p, encodeOne(filled<Heartbeat>(1), exampleKey())).size(), 1u);

  p.setSigning(exampleKey(), false);
  EXPECT_EQ(parseAll(p, v2).size(), 1u);
  EXPECT_EQ(parseAll(p, v1).size(), 1u);
  // Signed frames are still checked.
  auto other = exampleKey();
  other.secret[0] = 0xAA;
  EXPECT_TRUE(parseAll(p, encodeOne(filled<Heartbeat>(2), other, kTestNowUs + 10)).empty());
  EXPECT_EQ(p.stats().bad_signatures, 1u);
}

TEST(MavlinkSigning, WithoutAKeySignedFramesPassUnchecked) {
  auto other = exampleKey();
  other.secret[0] = 0xAA;
  Parser p;
  const auto got = parseAll(p, encodeOne(filled<Heartbeat>(1), other));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0].packet.is_signed);
}

TEST(MavlinkSigning, EncoderTimestampsIncreaseStrictlyWhateverTheClock) {
  Encoder e(1, 1);
  e.setSigning(exampleKey());
  std::vector<std::uint8_t> all;
  const std::uint64_t clocks[] = {kTestNowUs, kTestNowUs, kTestNowUs - 1'000'000, 0,
                                  kTestNowUs + 5};
  for (const std::uint64_t c : clocks) e.encode(Heartbeat{}, c, &all);
  Parser p;
  p.setSigning(exampleKey());
  const auto got = parseAll(p, all);
  ASSERT_EQ(got.size(), 5u);
  const std::uint64_t t0 = signingTimestamp(kTestNowUs);
  EXPECT_EQ(got[0].packet.signature_timestamp, t0);
  EXPECT_EQ(got[1].packet.signature_timestamp, t0 + 1);
  EXPECT_EQ(got[2].packet.signature_timestamp, t0 + 2);
  EXPECT_EQ(got[3].packet.signature_timestamp, t0 + 3);
  EXPECT_EQ(got[4].packet.signature_timestamp, t0 + 4);
}

TEST(MavlinkSigning, StreamTableFullRefusesNewStreams) {
  Parser p;
  p.setSigning(exampleKey());
  const std::uint64_t now = signingTimestamp(kTestNowUs);
  for (std::size_t i = 0; i < kMaxSigningStreams; ++i)
    ASSERT_EQ(parseAll(p, signedAt(static_cast<std::uint8_t>(i), 0, now + i)).size(), 1u);
  EXPECT_TRUE(parseAll(p, signedAt(200, 0, now + 100)).empty());
  EXPECT_EQ(p.stats().streams_full, 1u);
  EXPECT_EQ(parseAll(p, signedAt(3, 0, now + 100)).size(), 1u);  // a known stream still is
}

// --- No allocation in steady state ---

TEST(MavlinkAlloc, EncodeParseAndDecodeAllocateNothing) {
  Encoder e(1, 191);
  e.setSigning(exampleKey(), 1);
  Parser p;
  p.setSigning(exampleKey());
  std::vector<std::uint8_t> buf;
  buf.reserve(4 * kMaxFrameBytes);
  const auto sat = filled<SetAttitudeTarget>(1);
  const auto odo = filled<Odometry>(2);
  std::uint64_t now = kTestNowUs;
  float sum = 0;
  auto round = [&] {
    buf.clear();
    e.encode(sat, now, &buf);
    e.encode(odo, now, &buf);
    now += 1000;
    // Split in the middle of the second frame, so a partial frame is held in between.
    const std::size_t cut = buf.size() - 100;
    auto on = [&](const Packet& pk) {
      if (auto m = decode<SetAttitudeTarget>(pk)) sum += m->thrust;
      if (auto m = decode<Odometry>(pk)) sum += m->x;
    };
    p.feed(std::span(buf).first(cut), now, on);
    p.feed(std::span(buf).subspan(cut), now, on);
  };
  round();
  pingpose::test::startCountingAllocations();
  for (int i = 0; i < 100; ++i) round();
  EXPECT_EQ(pingpose::test::stopCountingAllocations(), 0);
  EXPECT_EQ(p.stats().frames_ok, 202u);
  EXPECT_NE(sum, 0.0f);
}

}  // namespace
}  // namespace pingpose::mavlink

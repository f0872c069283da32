// SessionReader on the files SessionWriter produces: every record kind read back as written,
// the bytes checked against the layout of docs/session-format.md by a parser of the test's
// own, and damage (short or foreign headers, records cut, bad CRCs and lengths, payloads that
// do not decode) reported by an error or issue that names what is wrong and where.
//
// The damaged inputs go through fromBytes, which owns an exactly sized heap copy, so in the
// sanitizer build (scripts/test.sh, build-asan) any read past the end of the input is an
// AddressSanitizer failure, not luck.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>

#include "pingpose/protocol/auth.hpp"
#include "pingpose/protocol/fragment.hpp"
#include "pingpose/session/format.hpp"
#include "test_helpers.hpp"

namespace pingpose::session {
namespace {

namespace pp = pingpose::protocol;
using test::TempDir;
using Bytes = std::vector<std::uint8_t>;

Bytes readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

std::uint64_t le(const Bytes& b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(b.at(at + i)) << (8 * i);
  return v;
}
void putLe(Bytes& b, std::size_t at, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b.at(at + i) = static_cast<std::uint8_t>(v >> (8 * i));
}

// The canonical bytes of a message (the codec quantises, e.g. positions to mm): two messages
// that encode alike are the same message as far as a session file is concerned.
Bytes encoded(const pp::Message& m) {
  std::array<std::uint8_t, pp::kMaxDatagramBytes> buf;
  const std::size_t n = pp::encodeUnsigned({}, m, buf);
  EXPECT_GT(n, 0u);
  // Bytes 0..13 are the header; the reader's copy has the sender's header fields.
  return Bytes(buf.begin() + pp::kHeaderBytes, buf.begin() + static_cast<std::ptrdiff_t>(n));
}

// One record as the test's own parser of the documented layout sees it.
struct ParsedRecord {
  std::uint64_t offset;
  std::uint8_t type;
  std::uint64_t time_us;
  Bytes payload;
};

// Parses a whole, undamaged file by docs/session-format.md; fails the test on any deviation.
std::vector<ParsedRecord> parseByTheDocument(const Bytes& b, std::size_t* header_bytes) {
  std::vector<ParsedRecord> out;
  EXPECT_TRUE(std::equal(kFileMagic.begin(), kFileMagic.end(), b.begin()));
  EXPECT_EQ(le(b, 8, 2), kFormatVersion);
  const std::size_t h = le(b, 10, 2);
  *header_bytes = h;
  EXPECT_EQ(le(b, 12, 4), 0u) << "flags are reserved";
  EXPECT_EQ(crc32({b.data(), h - 4}), le(b, h - 4, 4)) << "header CRC";
  const std::size_t name_len = b.at(24);
  const std::size_t version_len = b.at(25 + name_len);
  EXPECT_EQ(24 + 1 + name_len + 1 + version_len + 4, h) << "no header fields beyond version 1's";
  std::size_t off = h;
  while (off < b.size()) {
    const std::uint64_t length = le(b, off, 4);
    EXPECT_GE(length, 9u);
    EXPECT_LE(length, kMaxRecordLength);
    if (off + 4 + length + 4 > b.size()) {
      ADD_FAILURE() << "record at " << off << " runs past the end";
      break;
    }
    EXPECT_EQ(crc32({b.data() + off + 4, length}), le(b, off + 4 + length, 4))
        << "record CRC at " << off;
    out.push_back({off, b[off + 4], le(b, off + 5, 8),
                   Bytes(b.begin() + static_cast<std::ptrdiff_t>(off + 13),
                         b.begin() + static_cast<std::ptrdiff_t>(off + 4 + length))});
    off += 4 + length + 4;
  }
  return out;
}

pp::StateMessage state(std::uint64_t i) {
  pp::StateMessage s;
  s.time_us = 2000 + i * 16667;
  s.flight_state = pp::FlightState::kHovering;
  s.pose_valid = true;
  s.markers_valid = true;
  s.confidence = 0.75;
  s.position_m = {1.6 + 0.001 * static_cast<double>(i), -0.25, 0.8};
  s.rpy_rad = {0.01, -0.02, 3.1};
  s.velocity_m_s = {0.1, 0.0, -0.05};
  s.markers_px = {{{100.5, 200.25}, {300, 200}, {300, 400}, {100, 400}}};
  s.setpoint_position_m = {1.5, 0.0, 0.8};
  s.setpoint_yaw_rad = 3.14;
  s.truth = pp::StateMessage::Truth{{1.601, -0.251, 0.799}, {0.0, 0.0, 3.1}};
  return s;
}

// What the all-kinds session holds, to compare the reader's view with.
struct Written {
  pp::StateMessage state_as_message = state(0);
  pp::StateMessage state_as_datagram = state(1);
  pp::Event event{5, pp::Severity::kWarning, "low battery"};
  pp::Heartbeat heartbeat{pp::Role::kAgent, pp::FlightState::kArmed, true, 123456, 0xABCDEF01u, 7};
  pp::Thumbnail thumbnail{7, 160, 120, {0xFF, 0xD8, 1, 2, 3, 0xFF, 0xD9}};
  pp::Thumbnail fragmented_thumbnail{8, 32, 24, Bytes(2500, 0xAB)};
  pp::ConfigText config{12, std::string(3000, 'y') + "\nestimator:\n  rate_hz: 60\n"};
  pp::Command command{9, pp::SetSetpointCmd{1.5, 0.1, 0.9, 3.0}};
  pp::Ack ack{9, pp::CommandKind::kSetSetpoint, pp::AckStatus::kAccepted, "on its way"};
  pp::LinkStats link_stats{40000, 2, 500, 480, 3, {1, 0, 0, 0, 16}};
  pp::AutopilotStatus autopilot;
  std::uint32_t timeout_id = 10;
  GainChange gain_change;
  std::string note = "wind, \"gusty\"\nsecond line";
  Metadata metadata{{"role", "ground_station"}, {"config", "a: 1\nb: [2, 3]\n"}};
  Bytes unknown_payload{1, 2, 3, 4, 5};
  SourceAddress from4 = SourceAddress::ipv4({10, 0, 0, 2}, 14650);
  SourceAddress from6;

  Written() {
    gain_change.command_id = 11;
    gain_change.gains.axis = pp::Axis::kYaw;
    gain_change.gains.kp = 1.25;
    gain_change.gains.ki = -0.5;
    gain_change.gains.kd = 1e-3;
    gain_change.gains.limits_given = true;
    gain_change.gains.output_min = -2.5;
    gain_change.gains.output_max = 2.5;
    gain_change.gains.integral_limit = 0.75;
    from6.family = 6;
    from6.ip[15] = 1;
    from6.port = 5;
    autopilot.time_us = 41000;
    autopilot.connected = true;
    autopilot.landed_state = pp::LandedState::kOnGround;
    autopilot.battery_voltage_v = 12.6;
    autopilot.autopilot = "ArduPilot";
    autopilot.mode = "GUIDED_NOGPS";
    autopilot.phase = "idle";
    autopilot.link = "serial:/dev/ttyAMA0:921600";
  }
};

// Writes one record of every kind (and of a type this version does not know) at distinct
// times; returns the file's bytes.
Bytes writeAllKinds(const TempDir& dir, const Written& w) {
  const std::string path = dir.file("all.ppsession");
  auto created = SessionWriter::create(path, test::testWriterConfig());
  EXPECT_TRUE(created.ok()) << created.error();
  SessionWriter& wr = *created.value();
  EXPECT_TRUE(wr.writeMetadata(0, w.metadata));
  EXPECT_TRUE(wr.writeMessage(10, w.state_as_message));
  pp::Signer signer(pp::Key{}, 77);
  std::array<std::uint8_t, pp::kMaxDatagramBytes> buf;
  std::size_t n = signer.seal(w.state_as_datagram, pp::wallClockStamp10us(), buf);
  EXPECT_TRUE(wr.writeDatagram(20, std::span(buf.data(), n), w.from4));
  n = signer.seal(w.heartbeat, pp::wallClockStamp10us(), buf);
  EXPECT_TRUE(wr.writeDatagram(25, std::span(buf.data(), n), w.from6));
  // Dropped by the link: a record, not an item.
  EXPECT_TRUE(wr.writeDatagram(26, std::span(buf.data(), n), w.from4, pp::DropReason::kReplayed));
  EXPECT_TRUE(wr.writeMessage(30, w.event));
  EXPECT_TRUE(wr.writeThumbnail(40, w.thumbnail));
  EXPECT_TRUE(wr.writeCommand(50, w.command));
  EXPECT_TRUE(wr.writeMessage(55, w.ack));
  EXPECT_TRUE(wr.writeCommandTimeout(60, w.timeout_id));
  EXPECT_TRUE(wr.writeGainChange(70, w.gain_change));
  EXPECT_TRUE(wr.writeNote(80, w.note));
  EXPECT_TRUE(wr.writeMessage(85, w.link_stats));
  n = signer.seal(w.autopilot, pp::wallClockStamp10us(), buf);  // as a ground station records it
  EXPECT_TRUE(wr.writeDatagram(87, std::span(buf.data(), n), w.from4));
  EXPECT_TRUE(wr.writeConfig(90, w.config));
  std::uint64_t t = 100;
  for (const auto& f : pp::splitBlob(pp::ContentType::kThumbnail, 3,
                                     pp::encodeThumbnailBlob(w.fragmented_thumbnail))) {
    n = signer.seal(f, pp::wallClockStamp10us(), buf);
    EXPECT_TRUE(wr.writeDatagram(t++, std::span(buf.data(), n), w.from4));
  }
  EXPECT_TRUE(
      wr.writeRecord(static_cast<RecordType>(kMaxKnownRecordType + 1), 200, w.unknown_payload));
  EXPECT_EQ(wr.stats().failed_records, 0u);
  wr.close();
  return readFile(path);
}

template <typename T>
T only(const SessionReader& s, ItemKind kind) {
  EXPECT_EQ(s.countOf(kind), 1u) << toString(kind);
  const auto item = s.item(s.itemsOf(kind).at(0));
  if (!item) {
    ADD_FAILURE() << toString(kind) << " does not decode";
    return T{};
  }
  return std::get<T>(item->value);
}

TEST(SessionReaderRoundTrip, EveryRecordKindReadsBackAsWritten) {
  TempDir dir;
  const Written w;
  const Bytes bytes = writeAllKinds(dir, w);
  auto opened = SessionReader::open(dir.file("all.ppsession"));
  ASSERT_TRUE(opened.ok()) << opened.error();
  const SessionReader& s = *opened.value();
  EXPECT_TRUE(s.clean());
  EXPECT_EQ(s.fileBytes(), bytes.size());
  EXPECT_EQ(s.header().version, kFormatVersion);
  EXPECT_EQ(s.header().flags, 0u);
  EXPECT_EQ(s.header().writer_name, "test_session");
  EXPECT_EQ(s.header().writer_version, SessionWriterConfig{}.writer_version);
  EXPECT_GT(s.header().created_unix_us, 1'600'000'000'000'000);  // after 2020

  // Every item kind, once (states and thumbnails twice), with its record's time.
  for (int k = 0; k < kItemKindCount; ++k) {
    const auto kind = static_cast<ItemKind>(k);
    EXPECT_EQ(s.countOf(kind), kind == ItemKind::kState || kind == ItemKind::kThumbnail ? 2u : 1u)
        << toString(kind);
  }
  const std::map<ItemKind, std::vector<std::uint64_t>> times = {
      {ItemKind::kMetadata, {0}}, {ItemKind::kState, {10, 20}},      {ItemKind::kHeartbeat, {25}},
      {ItemKind::kEvent, {30}},   {ItemKind::kThumbnail, {40}},      {ItemKind::kCommand, {50}},
      {ItemKind::kAck, {55}},     {ItemKind::kCommandTimeout, {60}}, {ItemKind::kGainChange, {70}},
      {ItemKind::kNote, {80}},    {ItemKind::kLinkStats, {85}},      {ItemKind::kAutopilot, {87}},
      {ItemKind::kConfig, {90}}};
  for (const auto& [kind, ts] : times)
    for (std::size_t i = 0; i < ts.size(); ++i)
      EXPECT_EQ(s.itemTimeUs(s.itemsOf(kind)[i]), ts[i]) << toString(kind);

  // Messages: exactly what the codec carries.
  const auto states = s.itemsOf(ItemKind::kState);
  const auto first = s.item(states[0]);
  const auto second = s.item(states[1]);
  ASSERT_TRUE(first && second);
  EXPECT_EQ(encoded(std::get<pp::StateMessage>(first->value)), encoded(w.state_as_message));
  EXPECT_FALSE(first->source.has_value()) << "a message record has no source";
  EXPECT_EQ(encoded(std::get<pp::StateMessage>(second->value)), encoded(w.state_as_datagram));
  ASSERT_TRUE(second->source.has_value());
  EXPECT_EQ(second->source->toString(), "10.0.0.2:14650");
  const auto hb_item = s.item(s.itemsOf(ItemKind::kHeartbeat)[0]);
  ASSERT_TRUE(hb_item && hb_item->source);
  EXPECT_EQ(hb_item->source->toString(), "[0:0:0:0:0:0:0:1]:5");
  EXPECT_EQ(encoded(std::get<pp::Heartbeat>(hb_item->value)), encoded(w.heartbeat));
  EXPECT_EQ(encoded(only<pp::Event>(s, ItemKind::kEvent)), encoded(w.event));
  EXPECT_EQ(only<pp::Event>(s, ItemKind::kEvent).text, w.event.text);
  EXPECT_EQ(encoded(only<pp::Command>(s, ItemKind::kCommand)), encoded(w.command));
  EXPECT_EQ(encoded(only<pp::Ack>(s, ItemKind::kAck)), encoded(w.ack));
  EXPECT_EQ(only<pp::Ack>(s, ItemKind::kAck).reason, w.ack.reason);
  EXPECT_EQ(encoded(only<pp::LinkStats>(s, ItemKind::kLinkStats)), encoded(w.link_stats));
  EXPECT_EQ(only<pp::LinkStats>(s, ItemKind::kLinkStats).dropped, w.link_stats.dropped);
  EXPECT_EQ(encoded(only<pp::AutopilotStatus>(s, ItemKind::kAutopilot)), encoded(w.autopilot));
  EXPECT_EQ(only<pp::AutopilotStatus>(s, ItemKind::kAutopilot).link, w.autopilot.link);

  // Blobs and the session's own records: byte for byte.
  const auto thumbs = s.itemsOf(ItemKind::kThumbnail);
  const auto direct = std::get<pp::Thumbnail>(s.item(thumbs[0])->value);
  EXPECT_EQ(direct.time_us, w.thumbnail.time_us);
  EXPECT_EQ(direct.width_px, w.thumbnail.width_px);
  EXPECT_EQ(direct.height_px, w.thumbnail.height_px);
  EXPECT_EQ(direct.jpeg, w.thumbnail.jpeg);
  const auto reassembled = s.item(thumbs[1]);
  ASSERT_TRUE(reassembled.has_value());
  const auto& big = std::get<pp::Thumbnail>(reassembled->value);
  EXPECT_EQ(big.jpeg, w.fragmented_thumbnail.jpeg);
  EXPECT_EQ(big.width_px, w.fragmented_thumbnail.width_px);
  ASSERT_TRUE(reassembled->source.has_value());
  EXPECT_EQ(reassembled->source->toString(), "10.0.0.2:14650");
  const auto config = only<pp::ConfigText>(s, ItemKind::kConfig);
  EXPECT_EQ(config.command_id, w.config.command_id);
  EXPECT_EQ(config.yaml, w.config.yaml);
  EXPECT_EQ(only<CommandTimeout>(s, ItemKind::kCommandTimeout).command_id, w.timeout_id);
  const auto gc = only<GainChange>(s, ItemKind::kGainChange);
  EXPECT_EQ(gc.command_id, w.gain_change.command_id);
  EXPECT_EQ(gc.gains.axis, w.gain_change.gains.axis);
  EXPECT_EQ(gc.gains.limits_given, w.gain_change.gains.limits_given);
  EXPECT_EQ(gc.gains.kp, w.gain_change.gains.kp);
  EXPECT_EQ(gc.gains.ki, w.gain_change.gains.ki);
  EXPECT_EQ(gc.gains.kd, w.gain_change.gains.kd);
  EXPECT_EQ(gc.gains.output_min, w.gain_change.gains.output_min);
  EXPECT_EQ(gc.gains.output_max, w.gain_change.gains.output_max);
  EXPECT_EQ(gc.gains.integral_limit, w.gain_change.gains.integral_limit);
  EXPECT_EQ(only<Note>(s, ItemKind::kNote).text, w.note);
  EXPECT_EQ(only<Metadata>(s, ItemKind::kMetadata), w.metadata);
  EXPECT_EQ(s.metadata(), w.metadata);

  // The dropped datagram and the unknown type are records without items.
  std::map<int, int> per_type;
  for (std::size_t i = 0; i < s.recordCount(); ++i) ++per_type[static_cast<int>(s.record(i).type)];
  const int fragments = static_cast<int>(
      pp::splitBlob(pp::ContentType::kThumbnail, 3, pp::encodeThumbnailBlob(w.fragmented_thumbnail))
          .size());
  const int config_fragments = static_cast<int>(
      pp::splitBlob(pp::ContentType::kConfig, 12, pp::encodeConfigBlob(w.config)).size());
  EXPECT_GE(fragments, 2);
  EXPECT_EQ(s.itemTimeUs(thumbs[1]), 100u + static_cast<std::uint64_t>(fragments) - 1)
      << "a reassembled blob has the time of its last fragment";
  EXPECT_GE(config_fragments, 2);
  EXPECT_EQ(per_type[static_cast<int>(RecordType::kMetadata)], 1);
  // State, heartbeat (and its dropped copy), autopilot status and the thumbnail's fragments.
  EXPECT_EQ(per_type[static_cast<int>(RecordType::kDatagram)], 4 + fragments);
  EXPECT_EQ(per_type[static_cast<int>(RecordType::kMessage)], 4 + config_fragments);
  EXPECT_EQ(per_type[static_cast<int>(RecordType::kThumbnail)], 1);
  EXPECT_EQ(per_type[static_cast<int>(RecordType::kCommand)], 1);
  EXPECT_EQ(per_type[static_cast<int>(RecordType::kCommandTimeout)], 1);
  EXPECT_EQ(per_type[static_cast<int>(RecordType::kGainChange)], 1);
  EXPECT_EQ(per_type[static_cast<int>(RecordType::kNote)], 1);
  const RecordView unknown = s.record(s.recordCount() - 1);
  EXPECT_EQ(static_cast<int>(unknown.type), kMaxKnownRecordType + 1);
  EXPECT_EQ(unknown.time_us, 200u);
  EXPECT_EQ(Bytes(unknown.payload.begin(), unknown.payload.end()), w.unknown_payload);
  EXPECT_FALSE(s.item(s.itemCount()).has_value()) << "past the last item";
}

TEST(SessionReaderRoundTrip, TheBytesFollowTheDocumentedLayout) {
  TempDir dir;
  const Bytes bytes = writeAllKinds(dir, Written{});
  std::size_t header_bytes = 0;
  const auto parsed = parseByTheDocument(bytes, &header_bytes);
  auto r = SessionReader::fromBytes(bytes);
  ASSERT_TRUE(r.ok()) << r.error();
  const SessionReader& s = *r.value();
  ASSERT_EQ(s.recordCount(), parsed.size());
  EXPECT_EQ(parsed.front().offset, header_bytes);
  // The writer wrote in time order, so the reader's time order is the file order.
  for (std::size_t i = 0; i < parsed.size(); ++i) {
    const RecordView v = s.record(i);
    EXPECT_EQ(v.offset, parsed[i].offset) << i;
    EXPECT_EQ(static_cast<int>(v.type), parsed[i].type) << i;
    EXPECT_EQ(v.time_us, parsed[i].time_us) << i;
    EXPECT_EQ(Bytes(v.payload.begin(), v.payload.end()), parsed[i].payload) << i;
  }
  // Spot checks of payload layouts: command timeout (u32 id) and datagram prefix.
  for (const auto& p : parsed) {
    if (p.type == static_cast<int>(RecordType::kCommandTimeout)) {
      ASSERT_EQ(p.payload.size(), 4u);
      EXPECT_EQ(le(p.payload, 0, 4), 10u);
    }
    if (p.type == static_cast<int>(RecordType::kDatagram) && p.time_us == 20) {
      EXPECT_EQ(p.payload[0], 4);  // family
      EXPECT_EQ(p.payload[1], 10);
      EXPECT_EQ(p.payload[4], 2);
      EXPECT_EQ(le(p.payload, 17, 2), 14650u);
      EXPECT_EQ(p.payload[19], 0) << "accepted";
      EXPECT_EQ(p.payload[kDatagramPrefixBytes], pp::kMagic);
    }
  }
}

// --- Header damage: refused with an error that names the problem ------------------------

Bytes validHeaderAndOneNote(const TempDir& dir) {
  const std::string path = dir.file("one.ppsession");
  SessionWriterConfig config = test::testWriterConfig();
  config.overwrite = true;
  auto w = SessionWriter::create(path, config);
  EXPECT_TRUE(w.ok()) << w.error();
  w.value()->writeNote(1, "hello");
  w.value()->close();
  return readFile(path);
}

// Recomputes the header CRC after an edit, so that the check under test is the one reached.
void resealHeader(Bytes& b) {
  const std::size_t h = le(b, 10, 2);
  putLe(b, h - 4, crc32({b.data(), h - 4}), 4);
}

std::string openError(const Bytes& b) {
  auto r = SessionReader::fromBytes(b);
  EXPECT_FALSE(r.ok());
  return r.ok() ? std::string() : r.error();
}

TEST(SessionReaderHeader, AForeignFileIsNotASession) {
  TempDir dir;
  Bytes b = validHeaderAndOneNote(dir);
  for (std::size_t i = 0; i < kFileMagic.size(); ++i) {
    Bytes wrong = b;
    wrong[i] ^= 0x20;  // e.g. what a text-mode transfer or a case change would do
    EXPECT_EQ(openError(wrong), "not a pingpose session file (bad magic)") << i;
  }
  EXPECT_EQ(openError({}), "not a pingpose session file (bad magic)");
  const std::string text = "hello, this is a text file and not a session at all\n";
  EXPECT_EQ(openError(Bytes(text.begin(), text.end())), "not a pingpose session file (bad magic)");
}

TEST(SessionReaderHeader, AnUnknownVersionIsNamed) {
  TempDir dir;
  Bytes b = validHeaderAndOneNote(dir);
  putLe(b, 8, 2, 2);
  resealHeader(b);
  EXPECT_EQ(openError(b), "session format version 2 is not supported (this reader knows 1)");
  putLe(b, 8, 0, 2);
  resealHeader(b);
  EXPECT_EQ(openError(b), "session format version 0 is not supported (this reader knows 1)");
}

TEST(SessionReaderHeader, AHeaderCutAtAnyByteIsTruncatedOrNotASession) {
  TempDir dir;
  const Bytes b = validHeaderAndOneNote(dir);
  const std::size_t h = le(b, 10, 2);
  for (std::size_t cut = 0; cut < h; ++cut) {
    const std::string e = openError(Bytes(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(cut)));
    if (cut < kFileMagic.size())
      EXPECT_EQ(e, "not a pingpose session file (bad magic)") << cut;
    else if (cut < 12)  // the size field is cut too
      EXPECT_EQ(e, "session header is truncated (" + std::to_string(cut) + " bytes)") << cut;
    else
      EXPECT_EQ(e, "session header is truncated (" + std::to_string(cut) + " of " +
                       std::to_string(h) + " bytes)")
          << cut;
  }
  // The header alone is a valid, empty session.
  auto empty =
      SessionReader::fromBytes(Bytes(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(h)));
  ASSERT_TRUE(empty.ok()) << empty.error();
  EXPECT_TRUE(empty.value()->clean());
  EXPECT_EQ(empty.value()->recordCount(), 0u);
  EXPECT_EQ(empty.value()->startUs(), 0u);
}

TEST(SessionReaderHeader, BadSizesStringsAndCrcAreNamed) {
  TempDir dir;
  const Bytes good = validHeaderAndOneNote(dir);
  const std::size_t h = le(good, 10, 2);

  Bytes b = good;
  b[16] ^= 1;  // created time
  EXPECT_EQ(openError(b), "session header CRC mismatch");
  b = good;
  b[h - 1] ^= 0x80;  // the CRC itself
  EXPECT_EQ(openError(b), "session header CRC mismatch");

  // A size field below the fixed part cannot hold the CRC where the size says.
  b = good;
  putLe(b, 10, 12, 2);
  EXPECT_EQ(openError(b), "session header size 12 is below the minimum of 30 bytes");
  // Larger than the whole file.
  b = good;
  putLe(b, 10, 60000, 2);
  EXPECT_EQ(openError(b),
            "session header is truncated (" + std::to_string(good.size()) + " of 60000 bytes)");

  // The writer name's length byte pointing past the header (CRC resealed).
  b = good;
  b[24] = 250;
  resealHeader(b);
  EXPECT_EQ(openError(b), "session header is malformed (writer name and version overrun its " +
                              std::to_string(h) + " bytes)");
}

TEST(SessionReaderHeader, OpenNamesTheFile) {
  TempDir dir;
  const std::string missing = dir.file("missing.ppsession");
  auto r = SessionReader::open(missing);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find(missing), std::string::npos) << r.error();
  const std::string empty = dir.file("empty.ppsession");
  std::ofstream(empty).close();
  r = SessionReader::open(empty);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error(), empty + ": not a pingpose session file (bad magic)");
  const std::string foreign = dir.file("foreign.ppsession");
  Bytes b = validHeaderAndOneNote(dir);
  putLe(b, 8, 7, 2);
  resealHeader(b);
  std::ofstream(foreign, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  r = SessionReader::open(foreign);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error(),
            foreign + ": session format version 7 is not supported (this reader knows 1)");
}

// --- Record damage: reported as an issue, everything else read ----------------------------

struct Layout {
  std::size_t header_bytes = 0;
  std::vector<ParsedRecord> records;  // file order
  std::size_t end(std::size_t i) const {
    return records[i].offset + kRecordOverheadBytes + records[i].payload.size();
  }
};

Layout layoutOf(const Bytes& b) {
  Layout l;
  l.records = parseByTheDocument(b, &l.header_bytes);
  return l;
}

TEST(SessionReaderDamage, AFileCutMidRecordKeepsTheRecordsBeforeIt) {
  TempDir dir;
  const Written w;
  const Bytes full = writeAllKinds(dir, w);
  const Layout l = layoutOf(full);
  auto whole = SessionReader::fromBytes(full);
  ASSERT_TRUE(whole.ok());
  // Cut inside every record: at its first byte + 1, the middle of its prefix, its payload
  // and its CRC, and one byte short of its end.
  for (std::size_t i = 0; i < l.records.size(); ++i) {
    const std::size_t start = l.records[i].offset;
    const std::size_t end = l.end(i);
    for (std::size_t cut :
         {start + 1, start + 6, start + kRecordPrefixBytes, (start + end) / 2, end - 4, end - 1}) {
      if (cut <= start || cut >= end) continue;
      auto r = SessionReader::fromBytes(
          Bytes(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(cut)));
      ASSERT_TRUE(r.ok()) << cut << ": " << r.error();
      const SessionReader& s = *r.value();
      EXPECT_EQ(s.recordCount(), i) << "cut at " << cut << " in record " << i;
      ASSERT_EQ(s.issues().size(), 1u) << cut;
      const ReadIssue& issue = s.issues()[0];
      EXPECT_EQ(issue.kind, ReadIssue::Kind::kTruncatedTail);
      EXPECT_EQ(issue.offset, start);
      EXPECT_EQ(issue.bytes, cut - start);
      EXPECT_EQ(issue.message, "truncated tail at offset " + std::to_string(start) + " (" +
                                   std::to_string(cut - start) + " bytes)");
      // Every item of the cut file is one of the whole file's, and decodes.
      EXPECT_LE(s.itemCount(), whole.value()->itemCount());
      for (std::size_t k = 0; k < s.itemCount(); ++k) {
        EXPECT_TRUE(s.item(k).has_value()) << cut << " item " << k;
        EXPECT_EQ(s.itemTimeUs(k), whole.value()->itemTimeUs(k));
        EXPECT_EQ(s.itemKind(k), whole.value()->itemKind(k));
      }
    }
  }
  // Cut between records: clean, with exactly the records before the cut.
  for (std::size_t i = 0; i < l.records.size(); ++i) {
    auto r = SessionReader::fromBytes(
        Bytes(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(l.end(i))));
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r.value()->clean()) << i;
    EXPECT_EQ(r.value()->recordCount(), i + 1);
  }
}

TEST(SessionReaderDamage, AFragmentedBlobCutShortIsNotAnItem) {
  TempDir dir;
  const Written w;
  const Bytes full = writeAllKinds(dir, w);
  const Layout l = layoutOf(full);
  // The last fragment datagram of the fragmented thumbnail is the record before the unknown
  // one; cutting the file after the one before it leaves the transfer incomplete.
  const std::size_t last_fragment = l.records.size() - 2;
  ASSERT_EQ(l.records[last_fragment].type, static_cast<int>(RecordType::kDatagram));
  auto r = SessionReader::fromBytes(
      Bytes(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(l.end(last_fragment - 1))));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.value()->clean());
  EXPECT_EQ(r.value()->countOf(ItemKind::kThumbnail), 1u) << "only the unfragmented one";
}

TEST(SessionReaderDamage, BadCrcsAreACorruptRegionInTheMiddleAndATruncatedTailAtTheEnd) {
  TempDir dir;
  const Bytes full = writeAllKinds(dir, Written{});
  const Layout l = layoutOf(full);
  const std::size_t n = l.records.size();
  for (std::size_t i = 0; i < n; ++i) {
    Bytes b = full;
    b[l.end(i) - 2] ^= 0x01;  // in the stored CRC
    auto r = SessionReader::fromBytes(b);
    ASSERT_TRUE(r.ok());
    const SessionReader& s = *r.value();
    ASSERT_EQ(s.issues().size(), 1u) << i;
    const ReadIssue& issue = s.issues()[0];
    const std::size_t size = l.end(i) - l.records[i].offset;
    EXPECT_EQ(issue.offset, l.records[i].offset);
    if (i + 2 == n) {
      // The next record is of a type this reader does not know, which resynchronisation does
      // not trust (a known type is one of its plausibility checks): the rest is a tail.
      EXPECT_EQ(issue.kind, ReadIssue::Kind::kTruncatedTail);
      EXPECT_EQ(issue.bytes, full.size() - l.records[i].offset);
      EXPECT_EQ(s.recordCount(), n - 2);
      continue;
    }
    EXPECT_EQ(s.recordCount(), n - 1) << i;
    EXPECT_EQ(issue.bytes, size);
    if (i + 1 < n) {
      EXPECT_EQ(issue.kind, ReadIssue::Kind::kCorruptRegion) << i;
      EXPECT_EQ(issue.message, "corrupt region at offset " + std::to_string(l.records[i].offset) +
                                   " (" + std::to_string(size) + " bytes) skipped");
    } else {
      EXPECT_EQ(issue.kind, ReadIssue::Kind::kTruncatedTail);
    }
    // The records on either side are intact.
    for (std::size_t k = 0; k < s.recordCount(); ++k)
      EXPECT_NE(s.record(k).offset, l.records[i].offset);
  }
}

TEST(SessionReaderDamage, LengthsOutOfRangeOrPastTheEndAreCaught) {
  TempDir dir;
  const Bytes full = writeAllKinds(dir, Written{});
  const Layout l = layoutOf(full);
  const std::size_t n = l.records.size();
  const std::size_t mid = n / 2;
  const std::uint64_t mid_off = l.records[mid].offset;
  const std::uint64_t mid_size = l.end(mid) - mid_off;
  for (std::uint64_t length :
       {std::uint64_t{0}, std::uint64_t{8}, std::uint64_t{kMaxRecordLength} + 1,
        std::uint64_t{0xFFFFFFFF}, std::uint64_t{full.size()}}) {
    Bytes b = full;
    putLe(b, mid_off, length, 4);
    auto r = SessionReader::fromBytes(b);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value()->recordCount(), n - 1) << length;
    ASSERT_EQ(r.value()->issues().size(), 1u) << length;
    EXPECT_EQ(r.value()->issues()[0].kind, ReadIssue::Kind::kCorruptRegion);
    EXPECT_EQ(r.value()->issues()[0].offset, mid_off);
    EXPECT_EQ(r.value()->issues()[0].bytes, mid_size) << length;
  }
  // The last record's length reaching one byte past the end of the file.
  Bytes b = full;
  const std::uint64_t last_off = l.records[n - 1].offset;
  putLe(b, last_off, full.size() - last_off - 8 + 1, 4);
  auto r = SessionReader::fromBytes(b);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value()->recordCount(), n - 1);
  ASSERT_EQ(r.value()->issues().size(), 1u);
  EXPECT_EQ(r.value()->issues()[0].kind, ReadIssue::Kind::kTruncatedTail);
  EXPECT_EQ(r.value()->issues()[0].message, "truncated tail at offset " + std::to_string(last_off) +
                                                " (" + std::to_string(full.size() - last_off) +
                                                " bytes)");
}

TEST(SessionReaderDamage, RecordsWithAGoodCrcThatDoNotDecodeAreNamed) {
  TempDir dir;
  const std::string path = dir.file("undecodable.ppsession");
  auto created = SessionWriter::create(path, test::testWriterConfig());
  ASSERT_TRUE(created.ok());
  SessionWriter& wr = *created.value();
  const std::string not_a_mapping = "- a\n- list\n";
  const Bytes garbage = {0xB5, 0x02, 0x00};
  std::array<std::uint8_t, pp::kMaxDatagramBytes> buf;
  const std::size_t n = pp::encodeUnsigned({}, state(0), buf);
  const Bytes state_message(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  const std::vector<std::pair<RecordType, Bytes>> bad = {
      {RecordType::kMetadata, Bytes(not_a_mapping.begin(), not_a_mapping.end())},
      {RecordType::kDatagram, Bytes(5, 4)},  // shorter than the source prefix
      {RecordType::kMessage, garbage},
      {RecordType::kThumbnail, Bytes{1, 2}},
      {RecordType::kCommand, state_message},  // a message, but not a command
      {RecordType::kCommandTimeout, Bytes{1, 2, 3}},
      {RecordType::kGainChange, Bytes(kGainChangeBytes - 1, 0)},
  };
  std::uint64_t t = 0;
  for (const auto& [type, payload] : bad) {
    EXPECT_TRUE(wr.writeRecord(type, t, payload));
    t += 10;
    EXPECT_TRUE(wr.writeNote(t++, "still read"));
  }
  wr.close();
  auto r = SessionReader::open(path);
  ASSERT_TRUE(r.ok()) << r.error();
  const SessionReader& s = *r.value();
  EXPECT_EQ(s.recordCount(), 2 * bad.size());
  EXPECT_EQ(s.itemCount(), bad.size()) << "the notes only";
  EXPECT_EQ(s.countOf(ItemKind::kNote), bad.size());
  ASSERT_EQ(s.issues().size(), bad.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < s.recordCount(); ++i) {
    const RecordView v = s.record(i);
    if (v.type == RecordType::kNote) continue;
    const ReadIssue& issue = s.issues()[k++];
    EXPECT_EQ(issue.kind, ReadIssue::Kind::kUndecodable);
    EXPECT_EQ(issue.offset, v.offset);
    EXPECT_EQ(issue.bytes, kRecordOverheadBytes + v.payload.size());
    EXPECT_EQ(issue.message, std::string("undecodable ") + toString(v.type) + " record at offset " +
                                 std::to_string(v.offset));
  }
}

}  // namespace
}  // namespace pingpose::session

// Writer and reader: every record type round-trips, the index seeks and looks up events, and
// damaged files (truncated at every byte, corrupted in the middle, random bytes) are read
// up to the damage with the damage reported.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "pingpose/protocol/auth.hpp"
#include "pingpose/protocol/fragment.hpp"
#include "pingpose/session/format.hpp"
#include "test_helpers.hpp"

namespace pingpose::session {
namespace {

namespace pp = pingpose::protocol;
using test::TempDir;

std::vector<std::uint8_t> readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

pp::StateMessage state(std::uint64_t i) {
  pp::StateMessage s;
  s.time_us = 1000 + i * 16667;
  s.flight_state = pp::FlightState::kHovering;
  s.pose_valid = true;
  s.position_m = {1.6 + 0.001 * static_cast<double>(i), 0.0, 0.8};
  s.rpy_rad = {0.01, -0.02, 3.1};
  return s;
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}), 0xCBF43926u);
  // Incremental updates give the same value as one pass.
  std::uint32_t c = kCrc32Init;
  for (char ch : s) c = crc32Update(c, {reinterpret_cast<const std::uint8_t*>(&ch), 1});
  EXPECT_EQ(crc32Final(c), 0xCBF43926u);
}

TEST(SessionFile, EveryRecordTypeRoundTrips) {
  TempDir dir;
  const std::string path = dir.file("a.ppsession");
  {
    auto w = SessionWriter::create(path, test::testWriterConfig());
    ASSERT_TRUE(w.ok()) << w.error();
    auto& wr = *w.value();
    EXPECT_TRUE(wr.writeMetadata(0, {{"role", "ground_station"}, {"config", "a: 1\nb: [2, 3]\n"}}));
    EXPECT_TRUE(wr.writeMessage(10, state(0)));
    pp::Signer signer(pp::Key{}, 77);
    std::array<std::uint8_t, pp::kMaxDatagramBytes> buf;
    const std::size_t n = signer.seal(state(1), pp::wallClockStamp10us(), buf);
    EXPECT_TRUE(
        wr.writeDatagram(20, std::span(buf.data(), n), SourceAddress::ipv4({10, 0, 0, 2}, 14650)));
    // A datagram the link dropped is kept in the file but is not an item.
    EXPECT_TRUE(wr.writeDatagram(21, std::span(buf.data(), n),
                                 SourceAddress::ipv4({10, 0, 0, 9}, 1), pp::DropReason::kBadTag));
    EXPECT_TRUE(wr.writeMessage(30, pp::Event{5, pp::Severity::kWarning, "low battery"}));
    EXPECT_TRUE(wr.writeThumbnail(40, pp::Thumbnail{7, 160, 120, {0xFF, 0xD8, 1, 2, 0xFF, 0xD9}}));
    EXPECT_TRUE(wr.writeCommand(50, pp::Command{9, pp::SetSetpointCmd{1.5, 0.1, 0.9, 3.0}}));
    EXPECT_TRUE(wr.writeMessage(
        55, pp::Ack{9, pp::CommandKind::kSetSetpoint, pp::AckStatus::kAccepted, ""}));
    EXPECT_TRUE(wr.writeCommandTimeout(60, 10));
    pp::SetGainsCmd g;
    g.axis = pp::Axis::kYaw;
    g.kp = 1.25;
    g.limits_given = true;
    g.output_max = 2.5;
    EXPECT_TRUE(wr.writeGainChange(70, {11, g}));
    EXPECT_TRUE(wr.writeNote(80, "wind, \"gusty\"\nsecond line"));
    // Fragments of a thumbnail as datagrams: one item when complete.
    const auto blob = pp::encodeThumbnailBlob({8, 32, 24, std::vector<std::uint8_t>(3000, 0xAB)});
    std::uint64_t t = 90;
    for (const auto& f : pp::splitBlob(pp::ContentType::kThumbnail, 1, blob)) {
      const std::size_t m = signer.seal(f, pp::wallClockStamp10us(), buf);
      EXPECT_TRUE(wr.writeDatagram(t++, std::span(buf.data(), m),
                                   SourceAddress::ipv4({10, 0, 0, 2}, 14650)));
    }
    EXPECT_EQ(wr.stats().failed_records, 0u);
  }
  auto r = SessionReader::open(path);
  ASSERT_TRUE(r.ok()) << r.error();
  const auto& s = *r.value();
  EXPECT_TRUE(s.clean());
  EXPECT_EQ(s.header().writer_name, "test_session");
  EXPECT_EQ(s.metadata().at("role"), "ground_station");
  EXPECT_EQ(s.metadata().at("config"), "a: 1\nb: [2, 3]\n");
  ASSERT_EQ(s.countOf(ItemKind::kState), 2u);
  const auto st = s.item(s.itemsOf(ItemKind::kState)[1]);
  ASSERT_TRUE(st && st->source);
  EXPECT_EQ(st->source->toString(), "10.0.0.2:14650");
  EXPECT_NEAR(std::get<pp::StateMessage>(st->value).position_m[0], 1.601, 1e-3);
  ASSERT_EQ(s.countOf(ItemKind::kEvent), 1u);
  EXPECT_EQ(std::get<pp::Event>(s.item(s.itemsOf(ItemKind::kEvent)[0])->value).text, "low battery");
  ASSERT_EQ(s.countOf(ItemKind::kThumbnail), 2u);
  const auto th = std::get<pp::Thumbnail>(s.item(s.itemsOf(ItemKind::kThumbnail)[1])->value);
  EXPECT_EQ(th.width_px, 32);
  EXPECT_EQ(th.jpeg, std::vector<std::uint8_t>(3000, 0xAB));
  ASSERT_EQ(s.countOf(ItemKind::kCommand), 1u);
  const auto cmd = std::get<pp::Command>(s.item(s.itemsOf(ItemKind::kCommand)[0])->value);
  EXPECT_EQ(cmd.id, 9u);
  EXPECT_NEAR(std::get<pp::SetSetpointCmd>(cmd.body).z_m, 0.9, 1e-3);
  EXPECT_EQ(s.countOf(ItemKind::kAck), 1u);
  ASSERT_EQ(s.countOf(ItemKind::kCommandTimeout), 1u);
  EXPECT_EQ(
      std::get<CommandTimeout>(s.item(s.itemsOf(ItemKind::kCommandTimeout)[0])->value).command_id,
      10u);
  const auto gc = std::get<GainChange>(s.item(s.itemsOf(ItemKind::kGainChange)[0])->value);
  EXPECT_EQ(gc.command_id, 11u);
  EXPECT_EQ(gc.gains.axis, pp::Axis::kYaw);
  EXPECT_EQ(gc.gains.kp, 1.25);
  EXPECT_TRUE(gc.gains.limits_given);
  EXPECT_EQ(gc.gains.output_max, 2.5);
  EXPECT_EQ(std::get<Note>(s.item(s.itemsOf(ItemKind::kNote)[0])->value).text,
            "wind, \"gusty\"\nsecond line");
}

TEST(SessionFile, RecordsAndItemsComeInTimeOrderWithSeeking) {
  TempDir dir;
  const std::string path = dir.file("b.ppsession");
  {
    auto w = SessionWriter::create(path, test::testWriterConfig());
    ASSERT_TRUE(w.ok());
    // Written out of order (two threads of a ground station can interleave like this).
    for (std::uint64_t t : {300u, 100u, 200u, 100u, 500u}) w.value()->writeMessage(t, state(t));
    w.value()->writeMessage(150, pp::Event{0, pp::Severity::kInfo, "a"});
    w.value()->writeMessage(400, pp::Event{0, pp::Severity::kError, "b"});
  }
  auto r = SessionReader::open(path);
  ASSERT_TRUE(r.ok());
  const auto& s = *r.value();
  ASSERT_EQ(s.itemCount(), 7u);
  for (std::size_t i = 1; i < s.itemCount(); ++i) EXPECT_LE(s.itemTimeUs(i - 1), s.itemTimeUs(i));
  for (std::size_t i = 1; i < s.recordCount(); ++i)
    EXPECT_LE(s.record(i - 1).time_us, s.record(i).time_us);
  EXPECT_EQ(s.startUs(), 100u);
  EXPECT_EQ(s.endUs(), 500u);
  EXPECT_EQ(s.itemTimeUs(s.seekItem(160)), 200u);
  EXPECT_EQ(s.seekItem(501), s.itemCount());
  EXPECT_EQ(s.itemTimeUs(*s.latestOf(ItemKind::kState, 299)), 200u);
  EXPECT_FALSE(s.latestOf(ItemKind::kState, 99).has_value());
  EXPECT_EQ(s.eventsBetween(0, 1000).size(), 2u);
  EXPECT_EQ(s.eventsBetween(0, 1000, pp::Severity::kWarning).size(), 1u);
  EXPECT_EQ(s.eventsBetween(151, 399).size(), 0u);
  EXPECT_EQ(s.itemTimeUs(*s.nextEvent(150)), 400u);
  EXPECT_EQ(s.itemTimeUs(*s.previousEvent(400)), 150u);
  EXPECT_FALSE(s.nextEvent(400).has_value());
}

TEST(SessionWriter, RefusesToOverwriteAndValidatesConfig) {
  TempDir dir;
  const std::string path = dir.file("c.ppsession");
  ASSERT_TRUE(SessionWriter::create(path, test::testWriterConfig()).ok());
  auto again = SessionWriter::create(path, test::testWriterConfig());
  EXPECT_FALSE(again.ok());
  EXPECT_NE(again.error().find(path), std::string::npos);
  SessionWriterConfig bad = test::testWriterConfig();
  bad.flush_interval_s = 2;
  EXPECT_NE(bad.validate()->find("flush_interval_s"), std::string::npos);
}

TEST(SessionWriter, HandsRecordsToTheKernelWithinTheFlushInterval) {
  TempDir dir;
  const std::string path = dir.file("d.ppsession");
  auto w = SessionWriter::create(path, test::testWriterConfig());
  ASSERT_TRUE(w.ok());
  const std::size_t header_bytes = readFile(path).size();
  w.value()->writeMessage(0, state(0));
  w.value()->writeMessage(400000, state(1));
  EXPECT_EQ(readFile(path).size(), header_bytes) << "buffered: younger than 0.5 s";
  w.value()->writeMessage(500000, state(2));  // the first is now 0.5 s old
  auto r = SessionReader::fromBytes(readFile(path));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value()->countOf(ItemKind::kState), 3u);
  EXPECT_TRUE(r.value()->clean());
}

// A session written in memory, for the damage tests.
std::vector<std::uint8_t> smallSession(const TempDir& dir) {
  const std::string path = dir.file("small.ppsession");
  SessionWriterConfig config = test::testWriterConfig();
  config.overwrite = true;
  auto w = SessionWriter::create(path, config);
  EXPECT_TRUE(w.ok()) << w.error();
  for (std::uint64_t i = 0; i < 12; ++i) {
    w.value()->writeMessage(i * 1000, state(i));
    if (i % 4 == 0) w.value()->writeNote(i * 1000 + 1, "note " + std::to_string(i));
  }
  w.value()->close();
  return readFile(path);
}

TEST(SessionReader, TruncationAtAnyByteKeepsEveryCompleteRecord) {
  TempDir dir;
  const auto full = smallSession(dir);
  auto whole = SessionReader::fromBytes(full);
  ASSERT_TRUE(whole.ok());
  ASSERT_TRUE(whole.value()->clean());
  // Offsets where records end, from the intact file.
  std::vector<std::uint64_t> ends;
  for (std::size_t i = 0; i < whole.value()->recordCount(); ++i) {
    const auto v = whole.value()->record(i);
    ends.push_back(v.offset + kRecordOverheadBytes + v.payload.size());
  }
  std::sort(ends.begin(), ends.end());
  const std::uint64_t header_bytes = whole.value()->record(0).offset;
  for (std::size_t cut = 0; cut < full.size(); ++cut) {
    auto r =
        SessionReader::fromBytes({full.begin(), full.begin() + static_cast<std::ptrdiff_t>(cut)});
    if (cut < header_bytes) {
      EXPECT_FALSE(r.ok()) << cut;
      continue;
    }
    ASSERT_TRUE(r.ok()) << cut << ": " << r.error();
    const auto complete =
        static_cast<std::size_t>(std::upper_bound(ends.begin(), ends.end(), cut) - ends.begin());
    EXPECT_EQ(r.value()->recordCount(), complete) << cut;
    const bool at_boundary =
        cut == header_bytes || std::binary_search(ends.begin(), ends.end(), cut);
    if (at_boundary) {
      EXPECT_TRUE(r.value()->clean()) << cut;
    } else {
      ASSERT_EQ(r.value()->issues().size(), 1u) << cut;
      const auto& issue = r.value()->issues()[0];
      EXPECT_EQ(issue.kind, ReadIssue::Kind::kTruncatedTail);
      const std::uint64_t last_end = complete ? ends[complete - 1] : header_bytes;
      EXPECT_EQ(issue.offset, last_end);
      EXPECT_EQ(issue.bytes, cut - last_end);
      EXPECT_EQ(issue.message, "truncated tail at offset " + std::to_string(last_end) + " (" +
                                   std::to_string(cut - last_end) + " bytes)");
    }
  }
}

TEST(SessionReader, ACorruptRecordInTheMiddleIsSkippedAndReported) {
  TempDir dir;
  auto bytes = smallSession(dir);
  auto whole = SessionReader::fromBytes(bytes);
  const std::size_t n = whole.value()->recordCount();
  // Flip one byte in the payload of the fifth record in file order.
  std::vector<RecordView> by_offset;
  for (std::size_t i = 0; i < n; ++i) by_offset.push_back(whole.value()->record(i));
  std::sort(by_offset.begin(), by_offset.end(),
            [](auto& a, auto& b) { return a.offset < b.offset; });
  const auto victim = by_offset[4];
  bytes[victim.offset + kRecordPrefixBytes + 3] ^= 0x40;
  auto r = SessionReader::fromBytes(bytes);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value()->recordCount(), n - 1);
  ASSERT_EQ(r.value()->issues().size(), 1u);
  EXPECT_EQ(r.value()->issues()[0].kind, ReadIssue::Kind::kCorruptRegion);
  EXPECT_EQ(r.value()->issues()[0].offset, victim.offset);
  EXPECT_EQ(r.value()->issues()[0].bytes, kRecordOverheadBytes + victim.payload.size());
  // A corrupted length field: the same outcome.
  bytes = smallSession(dir);
  bytes[victim.offset + 1] ^= 0x10;
  r = SessionReader::fromBytes(bytes);
  EXPECT_EQ(r.value()->recordCount(), n - 1);
  EXPECT_EQ(r.value()->issues().size(), 1u);
}

TEST(SessionReader, RejectsNonSessionsAndBadHeaders) {
  EXPECT_FALSE(SessionReader::fromBytes({}).ok());
  EXPECT_FALSE(SessionReader::fromBytes(std::vector<std::uint8_t>(100, 0)).ok());
  TempDir dir;
  auto bytes = smallSession(dir);
  bytes[20] ^= 1;  // inside the created time: the header CRC fails
  auto r = SessionReader::fromBytes(bytes);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("CRC"), std::string::npos);
  bytes = smallSession(dir);
  bytes[8] = 9;  // version 9
  r = SessionReader::fromBytes(bytes);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("version 9"), std::string::npos);
  EXPECT_FALSE(SessionReader::open(dir.file("missing.ppsession")).ok());
}

TEST(SessionReader, SurvivesRandomBytesAndMutations) {
  TempDir dir;
  const auto valid = smallSession(dir);
  std::mt19937_64 rng(42);
  const std::size_t header = SessionReader::fromBytes(valid).value()->record(0).offset;
  for (int round = 0; round < 400; ++round) {
    std::vector<std::uint8_t> b = valid;
    const int kind = round % 4;
    if (kind == 0) {  // random bytes after a valid header
      b.resize(header + rng() % 3000);
      for (std::size_t i = header; i < b.size(); ++i) b[i] = static_cast<std::uint8_t>(rng());
    } else if (kind == 1) {  // flipped bytes anywhere after the header
      for (int k = 0; k < 1 + static_cast<int>(rng() % 8); ++k)
        b[header + rng() % (b.size() - header)] = static_cast<std::uint8_t>(rng());
    } else if (kind == 2) {  // large length fields
      const std::size_t at = header + rng() % (b.size() - header - 4);
      const std::uint32_t len = static_cast<std::uint32_t>(rng());
      std::memcpy(b.data() + at, &len, 4);
    } else {  // a valid record spliced in twice, and a chunk removed
      const std::size_t a = header + rng() % (b.size() - header);
      const std::size_t len = rng() % 200;
      b.insert(b.begin() + static_cast<std::ptrdiff_t>(a),
               valid.begin() + static_cast<std::ptrdiff_t>(header),
               valid.begin() + static_cast<std::ptrdiff_t>(std::min(valid.size(), header + len)));
      b.erase(b.begin() + static_cast<std::ptrdiff_t>(header + rng() % (b.size() - header) / 2),
              b.begin() + static_cast<std::ptrdiff_t>(header + (b.size() - header) / 2));
    }
    auto r = SessionReader::fromBytes(b);
    ASSERT_TRUE(r.ok());
    const auto& s = *r.value();
    // Every item decodes (or reports nullopt), nothing crashes.
    for (std::size_t i = 0; i < s.itemCount(); ++i) (void)s.item(i);
    for (const auto& issue : s.issues()) EXPECT_LE(issue.offset + issue.bytes, b.size());
  }
}

}  // namespace
}  // namespace pingpose::session

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "pingpose/protocol/codec.hpp"
#include "pingpose/protocol/fragment.hpp"

namespace pingpose::protocol {
namespace {

using Time = Reassembler::Clock::time_point;

std::vector<std::uint8_t> blobOf(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> b(n);
  for (auto& x : b) x = static_cast<std::uint8_t>(rng());
  return b;
}

TEST(Fragments, EachFitsOneDatagram) {
  const auto blob = blobOf(7000, 1);
  const auto frags = splitBlob(ContentType::kThumbnail, 1, blob);
  ASSERT_EQ(frags.size(), 7u);
  for (const auto& f : frags) {
    std::vector<std::uint8_t> buf(kMaxDatagramBytes);
    const std::size_t n = encodeUnsigned(Header{}, f, buf);
    ASSERT_GT(n, 0u);
    EXPECT_LE(n + kTagBytes, kMaxDatagramBytes);
  }
  EXPECT_TRUE(splitBlob(ContentType::kThumbnail, 1, blobOf(kMaxBlobBytes + 1, 2)).empty());
}

TEST(Reassembler, ShuffledAndDuplicatedFragmentsGiveTheBlobOnce) {
  const auto blob = blobOf(5000, 3);
  auto frags = splitBlob(ContentType::kThumbnail, 77, blob, 700);
  auto dup = frags;
  frags.insert(frags.end(), dup.begin(), dup.end());
  std::mt19937 rng(4);
  std::shuffle(frags.begin(), frags.end(), rng);
  Reassembler r;
  int completed = 0;
  for (const auto& f : frags) {
    if (auto b = r.add(1, f, Time{})) {
      ++completed;
      EXPECT_EQ(*b, blob);
    }
  }
  EXPECT_EQ(completed, 1);
  EXPECT_EQ(r.stats().completed, 1u);
}

TEST(Reassembler, IncompleteTransferIsDroppedWhenANewerOneStartsOrItTimesOut) {
  Reassembler r(std::chrono::milliseconds(500));
  const auto first = splitBlob(ContentType::kThumbnail, 1, blobOf(3000, 5), 1000);
  const auto second = splitBlob(ContentType::kThumbnail, 2, blobOf(3000, 6), 1000);
  EXPECT_FALSE(r.add(1, first[0], Time{}));
  EXPECT_FALSE(r.add(1, first[2], Time{}));  // first[1] lost
  std::optional<std::vector<std::uint8_t>> out;
  for (const auto& f : second) out = r.add(1, f, Time{});
  ASSERT_TRUE(out);
  EXPECT_EQ(*out, blobOf(3000, 6));
  EXPECT_EQ(r.stats().dropped_incomplete, 1u);
  // A straggler of the older transfer does not disturb anything.
  EXPECT_FALSE(r.add(1, first[1], Time{}));
  EXPECT_EQ(r.stats().completed, 1u);

  const auto third = splitBlob(ContentType::kThumbnail, 3, blobOf(3000, 7), 1000);
  EXPECT_FALSE(r.add(1, third[0], Time{}));
  r.expire(Time{} + std::chrono::milliseconds(400));
  EXPECT_EQ(r.inFlight(), 1u);
  r.expire(Time{} + std::chrono::milliseconds(600));
  EXPECT_EQ(r.inFlight(), 0u);
  EXPECT_EQ(r.stats().dropped_incomplete, 2u);
}

TEST(Reassembler, SendersAndContentTypesDoNotMix) {
  Reassembler r;
  const auto a = splitBlob(ContentType::kThumbnail, 1, blobOf(2000, 8), 1000);
  const auto b = splitBlob(ContentType::kConfig, 1, blobOf(2000, 9), 1000);
  EXPECT_FALSE(r.add(1, a[0], Time{}));
  EXPECT_FALSE(r.add(2, a[0], Time{}));
  EXPECT_FALSE(r.add(1, b[0], Time{}));
  EXPECT_EQ(r.inFlight(), 3u);
  EXPECT_TRUE(r.add(1, a[1], Time{}));
  EXPECT_TRUE(r.add(1, b[1], Time{}));
  EXPECT_TRUE(r.add(2, a[1], Time{}));
}

TEST(Reassembler, InconsistentFragmentsAreRejected) {
  Reassembler r;
  auto frags = splitBlob(ContentType::kThumbnail, 1, blobOf(2000, 10), 1000);
  EXPECT_FALSE(r.add(1, frags[0], Time{}));
  auto bad = frags[1];
  bad.total_size = 5000;  // disagrees with its transfer
  EXPECT_FALSE(r.add(1, bad, Time{}));
  bad = frags[1];
  bad.offset = 1900;  // runs past the end
  EXPECT_FALSE(r.add(1, bad, Time{}));
  bad = frags[1];
  bad.index = 5;
  EXPECT_FALSE(r.add(1, bad, Time{}));
  EXPECT_EQ(r.stats().rejected_fragments, 3u);
  EXPECT_TRUE(r.add(1, frags[1], Time{}));
}

TEST(Blobs, ThumbnailAndConfigRoundTrip) {
  Thumbnail t{123456789, 160, 120, blobOf(4321, 11)};
  auto back = decodeThumbnailBlob(encodeThumbnailBlob(t));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->time_us, t.time_us);
  EXPECT_EQ(back->width_px, 160);
  EXPECT_EQ(back->height_px, 120);
  EXPECT_EQ(back->jpeg, t.jpeg);
  auto c = decodeConfigBlob(encodeConfigBlob({99, "a: 1\n"}));
  ASSERT_TRUE(c);
  EXPECT_EQ(c->command_id, 99u);
  EXPECT_EQ(c->yaml, "a: 1\n");
  EXPECT_FALSE(decodeThumbnailBlob(std::vector<std::uint8_t>(9)));
  // An empty blob is one empty fragment and still completes.
  Reassembler r;
  const auto empty = splitBlob(ContentType::kConfig, 4, {});
  ASSERT_EQ(empty.size(), 1u);
  EXPECT_TRUE(r.add(1, empty[0], Time{}));
}

}  // namespace
}  // namespace pingpose::protocol

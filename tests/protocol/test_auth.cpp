#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "pingpose/protocol/auth.hpp"
#include "test_helpers.hpp"

namespace pingpose::protocol {
namespace {

namespace fs = std::filesystem;

class KeyFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pingpose_key_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(KeyFileTest, CreatedWithMode0600AndReadBackUnchanged) {
  const std::string path = (dir_ / "sub" / "link.key").string();
  auto created = loadOrCreateKeyFile(path);
  ASSERT_TRUE(created) << created.error();
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(st.st_size, 32);
  auto again = loadOrCreateKeyFile(path);
  ASSERT_TRUE(again) << again.error();
  EXPECT_EQ(again.value(), created.value());
  EXPECT_NE(created.value(), Key{});  // random, not zeros
}

TEST_F(KeyFileTest, AnExistingDirectoryKeepsItsPermissions) {
  // A key created in an existing shared directory (say /tmp) must not tighten it.
  fs::create_directories(dir_);
  ::chmod(dir_.c_str(), 01777);
  auto created = loadOrCreateKeyFile((dir_ / "link.key").string());
  ASSERT_TRUE(created) << created.error();
  struct stat st {};
  ASSERT_EQ(::stat(dir_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 01777u);
  // A directory it had to make is private.
  ASSERT_TRUE(loadOrCreateKeyFile((dir_ / "made" / "link.key").string()));
  ASSERT_EQ(::stat((dir_ / "made").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
}

TEST_F(KeyFileTest, ReadableByOthersIsRefusedNamingTheFile) {
  const std::string path = (dir_ / "link.key").string();
  ASSERT_TRUE(loadOrCreateKeyFile(path));
  ::chmod(path.c_str(), 0644);
  auto k = loadOrCreateKeyFile(path);
  ASSERT_FALSE(k);
  EXPECT_NE(k.error().find(path), std::string::npos) << k.error();
  EXPECT_NE(k.error().find("0644"), std::string::npos) << k.error();
  ::chmod(path.c_str(), 0640);
  EXPECT_FALSE(loadKeyFile(path));
}

TEST_F(KeyFileTest, WrongSizeIsRefusedAndHexIsAccepted) {
  fs::create_directories(dir_);
  const std::string path = (dir_ / "k").string();
  { std::ofstream(path) << "too short"; }
  ::chmod(path.c_str(), 0600);
  auto k = loadKeyFile(path);
  ASSERT_FALSE(k);
  EXPECT_NE(k.error().find("expected 32"), std::string::npos) << k.error();
  { std::ofstream(path) << toHex(test::exampleKey(), false) << "\n"; }
  auto hex = loadKeyFile(path);
  ASSERT_TRUE(hex) << hex.error();
  EXPECT_EQ(hex.value(), test::exampleKey());
  EXPECT_FALSE(loadKeyFile((dir_ / "missing").string()));
}

TEST(DefaultKeyPath, FollowsXdgConfigHome) {
  const char* old = std::getenv("XDG_CONFIG_HOME");
  const std::string saved = old ? old : "";
  ::setenv("XDG_CONFIG_HOME", "/tmp/xdgtest", 1);
  EXPECT_EQ(defaultKeyPath(), "/tmp/xdgtest/pingpose/link.key");
  if (old)
    ::setenv("XDG_CONFIG_HOME", saved.c_str(), 1);
  else
    ::unsetenv("XDG_CONFIG_HOME");
}

constexpr std::uint64_t kNow = 3'000'000'000'000ull;  // ~ 2024 in 10 us units since 2015

std::vector<std::uint8_t> seal(Signer& s, const Message& m, std::uint64_t stamp) {
  std::vector<std::uint8_t> buf(kMaxDatagramBytes);
  buf.resize(s.seal(m, stamp, buf));
  return buf;
}

TEST(Verifier, AcceptsValidAndRefusesReplayOfTheSameDatagram) {
  Signer signer(test::exampleKey(), 42);
  Verifier verifier(test::exampleKey());
  const auto d = seal(signer, Command{7, ArmCmd{}}, kNow);
  auto v = verifier.open(d, kNow);
  ASSERT_EQ(v.reason, DropReason::kNone);
  EXPECT_EQ(v.datagram->header.sender_id, 42);
  EXPECT_EQ(std::get<Command>(v.datagram->message).id, 7u);
  EXPECT_EQ(verifier.open(d, kNow).reason, DropReason::kReplayed);
  // The signer keeps stamps strictly increasing even when the clock stands still.
  const auto d2 = seal(signer, Command{8, ArmCmd{}}, kNow);
  EXPECT_EQ(verifier.open(d2, kNow).reason, DropReason::kNone);
  EXPECT_EQ(verifier.open(d, kNow).reason, DropReason::kReplayed);
}

TEST(Verifier, ReorderedOlderStampIsRefused) {
  Signer signer(test::exampleKey(), 42);
  Verifier verifier(test::exampleKey());
  const auto a = seal(signer, Heartbeat{}, kNow);
  const auto b = seal(signer, Heartbeat{}, kNow + 100);
  EXPECT_EQ(verifier.open(b, kNow).reason, DropReason::kNone);
  EXPECT_EQ(verifier.open(a, kNow).reason, DropReason::kReplayed);
}

TEST(Verifier, BadSignatureNeverAdvancesTheWindow) {
  Signer signer(test::exampleKey(), 42);
  Key other = test::exampleKey();
  other[0] ^= 1;
  Signer forger(other, 42);
  Verifier verifier(test::exampleKey());
  ASSERT_EQ(verifier.open(seal(signer, Heartbeat{}, kNow), kNow).reason, DropReason::kNone);
  // A forged datagram far in the future would lock the real sender out if it counted.
  EXPECT_EQ(verifier.open(seal(forger, Heartbeat{}, kNow + 100'000'000), kNow).reason,
            DropReason::kBadTag);
  auto tampered = seal(signer, Command{1, TakeOffCmd{0.8}}, kNow + 5);
  tampered[kHeaderBytes + 5] ^= 0x40;
  EXPECT_EQ(verifier.open(tampered, kNow).reason, DropReason::kBadTag);
  auto cut_tag = seal(signer, Heartbeat{}, kNow + 6);
  cut_tag.pop_back();
  EXPECT_EQ(verifier.open(cut_tag, kNow).reason, DropReason::kBadTag);
  EXPECT_EQ(verifier.open(seal(signer, Heartbeat{}, kNow + 10), kNow).reason, DropReason::kNone);
}

TEST(Verifier, NewSenderWithStaleStampIsRefused) {
  Signer signer(test::exampleKey(), 9);
  Verifier verifier(test::exampleKey());
  const std::uint64_t two_minutes = 120 * 100000;
  EXPECT_EQ(verifier.open(seal(signer, Heartbeat{}, kNow - two_minutes), kNow).reason,
            DropReason::kReplayed);
  EXPECT_EQ(verifier.open(seal(signer, Heartbeat{}, kNow - 100000), kNow).reason,
            DropReason::kNone);
}

TEST(Verifier, EvictedSendersCannotBeReplayed) {
  VerifierConfig cfg;
  cfg.max_senders = 2;
  Verifier verifier(test::exampleKey(), cfg);
  Signer a(test::exampleKey(), 1), b(test::exampleKey(), 2), c(test::exampleKey(), 3);
  const auto from_a = seal(a, Heartbeat{}, kNow);
  ASSERT_EQ(verifier.open(from_a, kNow).reason, DropReason::kNone);
  ASSERT_EQ(verifier.open(seal(b, Heartbeat{}, kNow + 1), kNow).reason, DropReason::kNone);
  ASSERT_EQ(verifier.open(seal(c, Heartbeat{}, kNow + 2), kNow).reason, DropReason::kNone);
  EXPECT_EQ(verifier.senderCount(), 2u);  // a was evicted
  EXPECT_EQ(verifier.open(from_a, kNow).reason, DropReason::kReplayed);
  EXPECT_EQ(verifier.open(seal(a, Heartbeat{}, kNow + 3), kNow).reason, DropReason::kNone);
}

TEST(Verifier, SizeAndGarbageAreCountedByReason) {
  Verifier verifier(test::exampleKey());
  std::vector<std::uint8_t> tiny(kHeaderBytes + kTagBytes - 1, kMagic);
  EXPECT_EQ(verifier.open(tiny, kNow).reason, DropReason::kTooShort);
  std::vector<std::uint8_t> big(kMaxDatagramBytes + 1, 0);
  EXPECT_EQ(verifier.open(big, kNow).reason, DropReason::kTooLong);
  std::mt19937 rng(5);
  for (int i = 0; i < 5000; ++i) {
    std::vector<std::uint8_t> g(rng() % 300);
    for (auto& x : g) x = static_cast<std::uint8_t>(rng());
    if (g.size() > 2 && (i & 1)) {
      g[0] = kMagic;
      g[1] = kProtocolVersion;
    }
    EXPECT_NE(verifier.open(g, kNow).reason, DropReason::kNone);
  }
  EXPECT_EQ(verifier.senderCount(), 0u);
}

TEST(Verifier, AuthenticatedButMalformedPayloadIsMalformed) {
  // Build header + payload by hand with a valid tag but a nonsense command body.
  std::vector<std::uint8_t> d(kMaxDatagramBytes);
  Header h;
  h.sender_id = 5;
  h.stamp_10us = kNow;
  d.resize(encodeUnsigned(h, Command{1, TakeOffCmd{1.0}}, d));
  d.pop_back();  // take_off argument now 3 bytes
  const auto tag = computeTag(test::exampleKey(), d);
  d.insert(d.end(), tag.begin(), tag.end());
  Verifier verifier(test::exampleKey());
  const Verified v = verifier.open(d, kNow);
  EXPECT_EQ(v.reason, DropReason::kMalformed);
  // Authentic, so answered with a reason naming the argument, and never taken twice.
  EXPECT_EQ(v.malformed_command, "take_off: arguments are 3 bytes, expected 4");
  EXPECT_EQ(v.malformed_command_id, 1u);
  EXPECT_EQ(v.malformed_command_kind, static_cast<std::uint8_t>(CommandKind::kTakeOff));
  EXPECT_EQ(verifier.senderCount(), 1u);
  EXPECT_EQ(verifier.open(d, kNow).reason, DropReason::kReplayed);
}

TEST(Verifier, ForgedMalformedDatagramNeitherParsesNorAdvancesTheWindow) {
  std::vector<std::uint8_t> d(kMaxDatagramBytes);
  Header h;
  h.sender_id = 5;
  h.stamp_10us = kNow;
  d.resize(encodeUnsigned(h, Command{1, TakeOffCmd{1.0}}, d));
  d.pop_back();
  const std::array<std::uint8_t, kTagBytes> wrong{};
  d.insert(d.end(), wrong.begin(), wrong.end());
  Verifier verifier(test::exampleKey());
  const Verified v = verifier.open(d, kNow);
  EXPECT_EQ(v.reason, DropReason::kBadTag);
  EXPECT_TRUE(v.malformed_command.empty());
  EXPECT_EQ(verifier.senderCount(), 0u);
}

TEST(Verifier, FarFutureStampIsDroppedAndDoesNotLockTheSenderOut) {
  Signer forger(test::exampleKey(), 9);
  Signer honest(test::exampleKey(), 9);
  Verifier verifier(test::exampleKey());
  std::vector<std::uint8_t> d(kMaxDatagramBytes);
  const std::uint64_t year = 365ull * 24 * 3600 * 100000;  // 10 us units
  d.resize(forger.seal(Heartbeat{}, kNow + year, d));
  EXPECT_EQ(verifier.open(d, kNow).reason, DropReason::kFutureStamp);
  std::vector<std::uint8_t> ok(kMaxDatagramBytes);
  ok.resize(honest.seal(Heartbeat{}, kNow + 1, ok));
  EXPECT_EQ(verifier.open(ok, kNow).reason, DropReason::kNone);
  // Within the bound (10 s) a stamp ahead is taken: clocks a little apart still work.
  std::vector<std::uint8_t> ahead(kMaxDatagramBytes);
  ahead.resize(honest.seal(Heartbeat{}, kNow + 5 * 100000, ahead));
  EXPECT_EQ(verifier.open(ahead, kNow).reason, DropReason::kNone);
}

TEST(Verifier, BoundDatagramsVerifyOnlyAgainstTheirSession) {
  Signer gs(test::exampleKey(), 7);
  Verifier agent(test::exampleKey());
  std::vector<std::uint8_t> d(kMaxDatagramBytes);
  d.resize(gs.seal(Command{3, ArmCmd{}}, kNow, d, std::uint64_t{0x1111}));
  EXPECT_EQ(d[3], kHeaderFlagBound);
  EXPECT_EQ(agent.open(d, kNow, std::uint64_t{0x2222}).reason, DropReason::kBadTag);
  EXPECT_EQ(agent.open(d, kNow).reason, DropReason::kBadTag);  // no session at all
  const Verified v = agent.open(d, kNow, std::uint64_t{0x1111});
  EXPECT_EQ(v.reason, DropReason::kNone);
  EXPECT_TRUE(v.bound);
}

}  // namespace
}  // namespace pingpose::protocol

// ReplaySource on a synthetic session (session::writeSyntheticSession) with an explicit clock:
// what the GroundSession holds at playback time t is exactly what the file holds up to t.
#include <gtest/gtest.h>

#include <filesystem>

#include "pingpose/gs/replay_source.hpp"
#include "pingpose/gs/session.hpp"
#include "pingpose/session/synthetic.hpp"

namespace pingpose::gs {
namespace {

namespace fs = std::filesystem;
using session::ItemKind;

class ReplayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = fs::temp_directory_path() /
            ("pingpose_gs_replay_" + std::to_string(::getpid()) + ".ppsession");
    fs::remove(path_);
    session::SessionWriterConfig wc;
    wc.background_flush = false;
    wc.sync_on_close = false;
    auto writer = session::SessionWriter::create(path_.string(), wc);
    ASSERT_TRUE(writer) << writer.error();
    session::SyntheticSessionConfig sc;
    sc.duration_s = 20;
    sc.thumbnail_rate_hz = 5;
    auto counts = session::writeSyntheticSession(*writer.value(), sc);
    ASSERT_TRUE(counts) << counts.error();
    counts_ = counts.value();
    writer.value()->close();
    auto reader = session::SessionReader::open(path_.string());
    ASSERT_TRUE(reader) << reader.error();
    reader_ = reader.value();
    ASSERT_EQ(reader_->countOf(ItemKind::kState), counts_.states);
    replay_ = std::make_unique<ReplaySource>(reader_);
    gs_ = std::make_unique<GroundSession>();
  }
  void TearDown() override { fs::remove(path_); }

  // Drains the replay into the session, starting the session over after a backwards seek.
  void pump() {
    if (replay_->takeReset()) gs_ = std::make_unique<GroundSession>();
    std::vector<TelemetryItem> items;
    replay_->drain(items);
    gs_->ingest(items);
  }
  std::size_t statesUpTo(std::uint64_t t_us) const {
    std::size_t n = 0;
    for (std::size_t i : reader_->itemsOf(ItemKind::kState)) n += reader_->itemTimeUs(i) <= t_us;
    return n;
  }
  std::size_t agentEvents() const {
    std::size_t n = 0;
    for (const auto& e : gs_->events()) n += e.local ? 0 : 1;
    return n;
  }
  // 30 fps frames of wall time.
  void run(double wall_s) {
    const int frames = static_cast<int>(wall_s * 30 + 0.5);
    for (int i = 0; i < frames; ++i) {
      replay_->advance(1.0 / 30);
      pump();
    }
  }

  fs::path path_;
  session::SyntheticSessionCounts counts_;
  std::shared_ptr<const session::SessionReader> reader_;
  std::unique_ptr<ReplaySource> replay_;
  std::unique_ptr<GroundSession> gs_;
};

TEST_F(ReplayTest, StatesUpToThePlaybackTime) {
  EXPECT_FALSE(replay_->live());
  EXPECT_FALSE(replay_->playing());
  pump();
  EXPECT_EQ(gs_->store().size(), statesUpTo(replay_->startUs()));
  run(1.0);  // paused: nothing moves
  EXPECT_EQ(replay_->timeUs(), replay_->startUs());

  replay_->play();
  run(5.0);
  EXPECT_NEAR(static_cast<double>(replay_->timeUs() - replay_->startUs()), 5e6, 2.0);
  EXPECT_EQ(gs_->store().size(), statesUpTo(replay_->timeUs()));
  EXPECT_GT(gs_->store().size(), 200u);
  EXPECT_EQ(gs_->store().size(), statesUpTo(replay_->timeUs()));
  EXPECT_TRUE(gs_->thumbnail().has_value());
  const auto th = reader_->latestOf(ItemKind::kThumbnail, replay_->timeUs());
  ASSERT_TRUE(th);
  EXPECT_EQ(gs_->thumbnail()->time_us,
            std::get<protocol::Thumbnail>(reader_->item(*th)->value).time_us);
}

TEST_F(ReplayTest, SpeedScalesTheClock) {
  replay_->play();
  replay_->setSpeed(4);
  const std::uint64_t t0 = replay_->timeUs();
  run(1.0);
  EXPECT_NEAR(static_cast<double>(replay_->timeUs() - t0), 4e6, 2.0);
  replay_->setSpeed(0.25);
  const std::uint64_t t1 = replay_->timeUs();
  run(2.0);
  EXPECT_NEAR(static_cast<double>(replay_->timeUs() - t1), 0.5e6, 2.0);
  EXPECT_EQ(gs_->store().size(), statesUpTo(replay_->timeUs()));
  replay_->setSpeed(100);
  EXPECT_EQ(replay_->speed(), kMaxReplaySpeed);
  replay_->setSpeed(0);
  EXPECT_EQ(replay_->speed(), kMinReplaySpeed);
}

TEST_F(ReplayTest, SeekingBackClearsAndRefills) {
  replay_->seek(replay_->startUs() + 12'000'000);
  EXPECT_FALSE(replay_->takeReset());  // forward: the store keeps filling
  pump();
  const std::size_t at12 = statesUpTo(replay_->timeUs());
  EXPECT_EQ(gs_->store().size(), at12);
  const std::size_t events12 = agentEvents();

  replay_->seek(replay_->startUs() + 3'000'000);
  pump();
  EXPECT_EQ(gs_->store().size(), statesUpTo(replay_->timeUs()));
  EXPECT_LT(gs_->store().size(), at12);
  EXPECT_LE(agentEvents(), events12);
  EXPECT_EQ(gs_->store().time(gs_->store().size() - 1),
            static_cast<double>(
                std::get<protocol::StateMessage>(
                    reader_->item(*reader_->latestOf(ItemKind::kState, replay_->timeUs()))->value)
                    .time_us) *
                1e-6);

  // To the end and beyond: paused at the end with every state delivered.
  replay_->play();
  replay_->setSpeed(8);
  run(4.0);
  EXPECT_FALSE(replay_->playing());
  EXPECT_EQ(replay_->timeUs(), replay_->endUs());
  EXPECT_EQ(gs_->store().size(), counts_.states);
  EXPECT_EQ(agentEvents(), counts_.events);
  // Play at the end starts over.
  replay_->play();
  EXPECT_EQ(replay_->timeUs(), replay_->startUs());
  pump();
  EXPECT_EQ(gs_->store().size(), statesUpTo(replay_->startUs()));
}

TEST_F(ReplayTest, EventStepping) {
  ASSERT_GT(counts_.events, 2u);
  ASSERT_TRUE(replay_->nextEvent());
  const auto first = reader_->nextEvent(replay_->startUs());
  ASSERT_TRUE(first);
  EXPECT_EQ(replay_->timeUs(), reader_->itemTimeUs(*first));
  ASSERT_TRUE(replay_->nextEvent());
  EXPECT_GT(replay_->timeUs(), reader_->itemTimeUs(*first));
  pump();
  EXPECT_EQ(agentEvents(), reader_->eventsBetween(0, replay_->timeUs()).size());
  ASSERT_TRUE(replay_->previousEvent());
  EXPECT_EQ(replay_->timeUs(), reader_->itemTimeUs(*first));
  EXPECT_TRUE(replay_->takeReset());
  replay_->seek(replay_->endUs());
  EXPECT_FALSE(replay_->nextEvent());
}

TEST_F(ReplayTest, CommandsAndAcksReachTheTracker) {
  replay_->seek(replay_->endUs());
  pump();
  EXPECT_EQ(gs_->commands().records().size(), counts_.commands);
  std::size_t final = 0;
  for (const auto& c : gs_->commands().records()) final += isFinal(c.phase) ? 1 : 0;
  EXPECT_GT(final, 0u);
  EXPECT_TRUE(gs_->config().has_value());
}

}  // namespace
}  // namespace pingpose::gs

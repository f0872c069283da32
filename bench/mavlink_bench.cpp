// The MAVLink codec's cost per message (docs/mavlink.md): encode (field list -> frame, CRC,
// signature) and parse + decode (frame -> CRC and signature checks, replay rules -> struct),
// unsigned and signed, for the vehicle link's busiest messages. Target: <= 1 us per message.
// Run: pingpose-bench-mavlink --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "pingpose/mavlink/codec.hpp"

namespace {

namespace pm = pingpose::mavlink;

constexpr std::uint64_t kNowUs = 1717200000ull * 1000000ull;

pm::SigningKey benchKey() {
  pm::SigningKey k;
  for (std::size_t i = 0; i < k.secret.size(); ++i) k.secret[i] = static_cast<std::uint8_t>(i);
  return k;
}

// Every byte of the payload non-zero, so no frame is truncated (the longest frames).
template <class Msg>
Msg sample() {
  std::array<std::uint8_t, pm::kMaxPayloadBytes> pattern;
  for (std::size_t i = 0; i < pattern.size(); ++i)
    pattern[i] = static_cast<std::uint8_t>(7 * i + 1);
  return pm::decodePayload<Msg>(pattern);
}

template <class Msg, bool kSigned>
void BM_Encode(benchmark::State& state) {
  pm::Encoder e(1, pm::MAV_COMP_ID_ONBOARD_COMPUTER);
  if (kSigned) e.setSigning(benchKey(), 1);
  const Msg m = sample<Msg>();
  std::vector<std::uint8_t> out;
  out.reserve(pm::kMaxFrameBytes);
  std::uint64_t now = kNowUs;
  for (auto _ : state) {
    out.clear();
    e.encode(m, now, &out);
    now += 1000;
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * out.size()));
  state.counters["frame_bytes"] = static_cast<double>(out.size());
}

// One frame fed and decoded per iteration, from a batch of distinct frames (increasing
// signature timestamps); a fresh parser per pass over the batch, so no frame is a replay.
template <class Msg, bool kSigned>
void BM_ParseDecode(benchmark::State& state) {
  constexpr std::size_t kBatch = 1024;
  pm::Encoder e(1, pm::MAV_COMP_ID_AUTOPILOT1);
  if (kSigned) e.setSigning(benchKey(), 1);
  const Msg m = sample<Msg>();
  std::vector<std::uint8_t> bytes;
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i < kBatch; ++i) {
    starts.push_back(bytes.size());
    e.encode(m, kNowUs + i * 1000, &bytes);
  }
  starts.push_back(bytes.size());
  auto parser = std::make_unique<pm::Parser>();
  if (kSigned) parser->setSigning(benchKey());
  std::size_t i = 0;
  std::uint64_t decoded = 0;
  for (auto _ : state) {
    if (i == kBatch) {
      i = 0;
      parser = std::make_unique<pm::Parser>();
      if (kSigned) parser->setSigning(benchKey());
    }
    const std::span<const std::uint8_t> frame(bytes.data() + starts[i], starts[i + 1] - starts[i]);
    ++i;
    parser->feed(frame, kNowUs, [&](const pm::Packet& p) {
      if (auto msg = pm::decode<Msg>(p)) {
        benchmark::DoNotOptimize(*msg);
        ++decoded;
      }
    });
  }
  if (decoded != static_cast<std::uint64_t>(state.iterations()))
    state.SkipWithError("a frame was not decoded");
  state.counters["frame_bytes"] = static_cast<double>(starts[1] - starts[0]);
}

#define PINGPOSE_MAVLINK_BENCH(Msg)                                                 \
  BENCHMARK(BM_Encode<pm::Msg, false>)->Name("Encode/" #Msg "/unsigned");           \
  BENCHMARK(BM_Encode<pm::Msg, true>)->Name("Encode/" #Msg "/signed");              \
  BENCHMARK(BM_ParseDecode<pm::Msg, false>)->Name("ParseDecode/" #Msg "/unsigned"); \
  BENCHMARK(BM_ParseDecode<pm::Msg, true>)->Name("ParseDecode/" #Msg "/signed");

PINGPOSE_MAVLINK_BENCH(SetAttitudeTarget)
PINGPOSE_MAVLINK_BENCH(Odometry)
PINGPOSE_MAVLINK_BENCH(Heartbeat)
PINGPOSE_MAVLINK_BENCH(AttitudeQuaternion)

}  // namespace

BENCHMARK_MAIN();

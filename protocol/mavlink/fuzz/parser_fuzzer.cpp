// libFuzzer target for the MAVLink parser. Each input is fed (1) whole and in chunks to an
// unsigned parser, which must agree on every packet and counter; every packet must decode and
// re-encode to its own payload bytes, and re-signed with the fuzz key must be accepted once by
// a signing parser and refused as a replay the second time; (2) whole to a parser that
// requires signatures, whose packets must all be signed.
// With PINGPOSE_FUZZ_WRITE_SEEDS=DIR, LLVMFuzzerInitialize writes valid frames into DIR.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "pingpose/mavlink/codec.hpp"

namespace pm = pingpose::mavlink;

namespace {

pm::SigningKey fuzzKey() {
  pm::SigningKey k;
  for (std::size_t i = 0; i < k.secret.size(); ++i) k.secret[i] = static_cast<std::uint8_t>(i);
  return k;
}

constexpr std::uint64_t kNowUs = 1717200000ull * 1000000ull;  // 2024-06-01

struct Seen {
  std::uint32_t msg_id;
  std::uint8_t version, seq, system_id, component_id, link_id;
  bool is_signed;
  std::uint64_t timestamp;
  std::vector<std::uint8_t> payload;
  bool operator==(const Seen&) const = default;
};

Seen seen(const pm::Packet& p) {
  return {p.msg_id,
          p.version,
          p.seq,
          p.system_id,
          p.component_id,
          p.link_id,
          p.is_signed,
          p.signature_timestamp,
          {p.payload.begin(), p.payload.end()}};
}

bool sameStats(const pm::ParserStats& a, const pm::ParserStats& b) {
  return a.frames_ok == b.frames_ok && a.crc_errors == b.crc_errors &&
         a.unknown_ids == b.unknown_ids && a.bad_signatures == b.bad_signatures &&
         a.replayed == b.replayed && a.unsigned_rejected == b.unsigned_rejected &&
         a.incompat_rejected == b.incompat_rejected && a.bytes_dropped == b.bytes_dropped &&
         a.streams_full == b.streams_full;
}

void writeSeed(const std::string& dir, int n, const std::vector<std::uint8_t>& bytes) {
  const std::string path = dir + "/seed_" + std::to_string(n);
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
  }
}

void writeSeeds(const std::string& dir) {
  pm::Encoder plain(1, 1);
  pm::Encoder signer(1, 1);
  signer.setSigning(fuzzKey(), 2);
  std::array<std::uint8_t, pm::kMaxPayloadBytes> pattern;
  for (std::size_t i = 0; i < pattern.size(); ++i)
    pattern[i] = static_cast<std::uint8_t>(7 * i + 1);
  std::vector<std::uint8_t> all;
  int n = 0;
  pm::forEachMessageType([&]<class Msg>(std::type_identity<Msg>) {
    const Msg m = pm::decodePayload<Msg>(pattern);
    std::vector<std::uint8_t> a, b;
    plain.encode(m, kNowUs, &a);
    signer.encode(m, kNowUs, &b);
    writeSeed(dir, n++, a);
    writeSeed(dir, n++, b);
    all.insert(all.end(), a.begin(), a.end());
    all.insert(all.end(), b.begin(), b.end());
  });
  // A MAVLink 1 heartbeat (node-mavlink's) and everything in one stream.
  writeSeed(dir, n++,
            {0xfe, 0x09, 0x07, 0x01, 0x01, 0x00, 0x00, 0x00, 0x04, 0x06, 0x02, 0x0c, 0x81, 0x04,
             0x03, 0x6d, 0x71});
  writeSeed(dir, n++, all);
}

// The payload m re-encodes to must be the packet's, up to the message's length.
template <class Msg>
void checkRoundTrip(const pm::Packet& p) {
  const auto m = pm::decode<Msg>(p);
  if (!m) __builtin_trap();
  std::array<std::uint8_t, pm::kMaxPayloadBytes> again{};
  const std::size_t n = pm::encodePayload(*m, again);
  if (p.payload.size() < n || std::memcmp(again.data(), p.payload.data(), n) != 0) __builtin_trap();

  pm::Encoder e(p.system_id, p.component_id);
  e.setSigning(fuzzKey(), p.link_id);
  std::vector<std::uint8_t> frame;
  e.encode(*m, kNowUs, &frame);
  pm::Parser k;
  k.setSigning(fuzzKey());
  int got = 0;
  auto on = [&](const pm::Packet& q) {
    ++got;
    if (q.msg_id != Msg::kId || !q.is_signed || q.payload.size() < n ||
        std::memcmp(q.payload.data(), again.data(), n) != 0)
      __builtin_trap();
  };
  k.feed(frame, kNowUs, on);
  if (got != 1) __builtin_trap();
  k.feed(frame, kNowUs, on);
  if (got != 1 || k.stats().replayed != 1) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("PINGPOSE_FUZZ_WRITE_SEEDS")) writeSeeds(dir);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> in(data, size);

  // (1) whole and in chunks
  std::vector<Seen> whole, chunked;
  pm::Parser a;
  a.feed(in, kNowUs, [&](const pm::Packet& p) {
    whole.push_back(seen(p));
    const pm::MessageInfo* info = pm::findMessage(p.msg_id);
    if (info == nullptr || p.payload.size() < info->length) __builtin_trap();
    pm::forEachMessageType([&]<class Msg>(std::type_identity<Msg>) {
      if (p.msg_id == Msg::kId) checkRoundTrip<Msg>(p);
    });
  });
  pm::Parser b;
  const std::size_t chunk = size == 0 ? 1 : 1 + data[0] % 61;
  for (std::size_t at = 0; at < size; at += chunk) {
    b.feed(in.subspan(at, std::min(chunk, size - at)), kNowUs,
           [&](const pm::Packet& p) { chunked.push_back(seen(p)); });
  }
  if (whole != chunked || !sameStats(a.stats(), b.stats()) || a.pendingBytes() != b.pendingBytes())
    __builtin_trap();
  if (a.stats().bytes_dropped + a.pendingBytes() > size) __builtin_trap();

  // (2) signatures required
  pm::Parser k;
  k.setSigning(fuzzKey());
  k.feed(in, kNowUs, [&](const pm::Packet& p) {
    if (!p.is_signed || p.version != 2) __builtin_trap();
  });
  return 0;
}

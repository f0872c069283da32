// libFuzzer target for the receive path: verify + decode of a datagram. Inputs are tried
// (1) as received datagrams, (2) as unsigned header + payload, and (3) re-signed with the
// fuzz key so the full verify -> decode -> re-encode path is reached despite the MAC.
// With PINGPOSE_FUZZ_WRITE_SEEDS=DIR, LLVMFuzzerInitialize writes valid seeds into DIR.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "pingpose/protocol/auth.hpp"
#include "pingpose/protocol/codec.hpp"
#include "pingpose/protocol/fragment.hpp"

namespace pp = pingpose::protocol;

namespace {

pp::Key fuzzKey() {
  pp::Key k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i);
  return k;
}

constexpr std::uint64_t kStamp = 28399680000000ull;

void writeSeed(const std::string& dir, int n, const std::vector<std::uint8_t>& bytes) {
  const std::string path = dir + "/seed_" + std::to_string(n);
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
  }
}

void writeSeeds(const std::string& dir) {
  pp::StateMessage state;
  state.flight_state = pp::FlightState::kHovering;
  state.position_m = {1.6, 0, 0.8};
  state.truth = pp::StateMessage::Truth{};
  pp::AutopilotStatus autopilot;
  autopilot.connected = true;
  autopilot.autopilot = "PX4";
  autopilot.mode = "OFFBOARD";
  autopilot.phase = "engaged";
  autopilot.link = "udp-listen:0.0.0.0:14540";
  const std::vector<pp::Message> messages = {
      pp::Heartbeat{},
      state,
      pp::StateMessage{},
      pp::Event{1, pp::Severity::kWarning, "pose lost"},
      pp::Fragment{pp::ContentType::kThumbnail, 1, 0, 2, 0, 20, std::vector<std::uint8_t>(10, 1)},
      pp::Command{1, pp::TakeOffCmd{0.8}},
      pp::Command{2, pp::SetGainsCmd{pp::Axis::kThrust, 1, 0.1, 0.2, true, -1, 1, 0.5}},
      pp::Command{3, pp::SetSetpointCmd{1.6, 0, 0.8, 3.14}},
      pp::Command{4, pp::SetThumbnailsCmd{}},
      pp::Command{5, pp::SetColourThresholdsCmd{}},
      pp::Command{6, pp::EmergencyStopCmd{}},
      pp::Command{7, pp::GetSchemaCmd{3}},
      pp::Ack{1, pp::CommandKind::kTakeOff, pp::AckStatus::kInProgress, "climbing"},
      autopilot,
  };
  int n = 0;
  pp::Signer signer(fuzzKey(), 77);
  for (const auto& m : messages) {
    std::vector<std::uint8_t> buf(pp::kMaxDatagramBytes);
    pp::Header h;
    h.sender_id = 77;
    h.stamp_10us = kStamp;
    buf.resize(pp::encodeUnsigned(h, m, buf));
    writeSeed(dir, n++, buf);
    std::vector<std::uint8_t> sealed(pp::kMaxDatagramBytes);
    sealed.resize(signer.seal(m, kStamp, sealed));
    writeSeed(dir, n++, sealed);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("PINGPOSE_FUZZ_WRITE_SEEDS")) writeSeeds(dir);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const pp::Key key = fuzzKey();
  const std::span<const std::uint8_t> in(data, size);

  {  // (1) as received: almost always a bad tag, must never be accepted or crash
    pp::Verifier v(key);
    const auto r = v.open(in, kStamp);
    (void)r;
  }
  // (2) unsigned decode
  (void)pp::decodeUnsigned(in);

  // (3) re-signed
  if (size < pp::kHeaderBytes || size + pp::kTagBytes > pp::kMaxDatagramBytes) return 0;
  std::vector<std::uint8_t> sealed(in.begin(), in.end());
  const auto tag = pp::computeTag(key, in);
  sealed.insert(sealed.end(), tag.begin(), tag.end());
  pp::Verifier v(key);
  const auto header = pp::decodeHeader(in);
  const std::uint64_t now = header ? header->stamp_10us : kStamp;
  const auto r = v.open(sealed, now);
  if (!r.datagram) return 0;

  // Anything accepted must survive re-encoding, and replaying it must be refused.
  std::vector<std::uint8_t> again(pp::kMaxDatagramBytes);
  again.resize(pp::encodeUnsigned(r.datagram->header, r.datagram->message, again));
  const auto back = pp::decodeUnsigned(again);
  if (!back || back->message.index() != r.datagram->message.index()) __builtin_trap();
  if (v.open(sealed, now).reason != pp::DropReason::kReplayed) __builtin_trap();

  if (const auto* f = std::get_if<pp::Fragment>(&r.datagram->message)) {
    pp::Reassembler reassembler;
    if (auto blob = reassembler.add(1, *f, {})) {
      (void)pp::decodeThumbnailBlob(*blob);
      (void)pp::decodeConfigBlob(*blob);
    }
  }
  return 0;
}

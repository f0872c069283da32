#include "pingpose/mavlink/codec.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace pingpose::mavlink {

namespace {

// OpenSSL's SHA-256 (it uses the CPU's SHA extensions where there are some: x86 SHA-NI,
// ARMv8 SHA2); the algorithm is fetched once and each thread keeps one digest context.
const EVP_MD* sha256() {
  static EVP_MD* const md = EVP_MD_fetch(nullptr, "SHA256", nullptr);
  if (!md) throw std::runtime_error("OpenSSL has no SHA256");
  return md;
}

EVP_MD_CTX* digestContext() {
  struct Free {
    void operator()(EVP_MD_CTX* c) const { EVP_MD_CTX_free(c); }
  };
  thread_local const std::unique_ptr<EVP_MD_CTX, Free> ctx(EVP_MD_CTX_new());
  if (!ctx) throw std::runtime_error("OpenSSL: no digest context");
  return ctx.get();
}

int hexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::uint64_t getLe48(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 6; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

// The CRC a frame carries: over everything after the magic byte up to the CRC, then CRC_EXTRA.
std::uint16_t frameCrc(std::span<const std::uint8_t> header_and_payload, std::uint8_t extra) {
  return crcAccumulate(extra, crcAccumulateFast(header_and_payload.subspan(1), kCrcInit));
}

}  // namespace

std::optional<SigningKey> parseSigningKeyHex(std::string_view hex) {
  SigningKey key;
  if (hex.size() != 2 * key.secret.size()) return std::nullopt;
  for (std::size_t i = 0; i < key.secret.size(); ++i) {
    const int hi = hexDigit(hex[2 * i]), lo = hexDigit(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    key.secret[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return key;
}

std::array<std::uint8_t, 6> frameSignature(const SigningKey& key,
                                           std::span<const std::uint8_t> frame_to_timestamp) {
  EVP_MD_CTX* ctx = digestContext();
  std::uint8_t hash[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  if (EVP_DigestInit_ex2(ctx, sha256(), nullptr) != 1 ||
      EVP_DigestUpdate(ctx, key.secret.data(), key.secret.size()) != 1 ||
      EVP_DigestUpdate(ctx, frame_to_timestamp.data(), frame_to_timestamp.size()) != 1 ||
      EVP_DigestFinal_ex(ctx, hash, &n) != 1 || n != 32)
    throw std::runtime_error("OpenSSL: SHA-256 failed");
  std::array<std::uint8_t, 6> sig;
  std::memcpy(sig.data(), hash, sig.size());
  return sig;
}

// --- Encoder ---

void Encoder::setSigning(std::optional<SigningKey> key, std::uint8_t link_id) {
  if (key) sha256();  // fails here, not on the first frame, without SHA-256
  key_ = key;
  link_id_ = link_id;
}

void Encoder::appendFrame(std::uint32_t msg_id, std::uint8_t crc_extra,
                          std::span<const std::uint8_t> payload, std::uint64_t now_unix_us,
                          std::vector<std::uint8_t>* out) {
  std::size_t len = payload.size();
  while (len > 1 && payload[len - 1] == 0) --len;
  const bool sign = key_.has_value();
  const std::size_t body = kHeaderBytesV2 + len;
  const std::size_t at = out->size();
  out->resize(at + body + kCrcBytes + (sign ? kSignatureBytes : 0));
  std::uint8_t* f = out->data() + at;
  f[0] = kMagicV2;
  f[1] = static_cast<std::uint8_t>(len);
  f[2] = sign ? kIncompatSigned : 0;
  f[3] = 0;
  f[4] = seq_++;
  f[5] = system_id_;
  f[6] = component_id_;
  f[7] = static_cast<std::uint8_t>(msg_id);
  f[8] = static_cast<std::uint8_t>(msg_id >> 8);
  f[9] = static_cast<std::uint8_t>(msg_id >> 16);
  std::memcpy(f + kHeaderBytesV2, payload.data(), len);
  const std::uint16_t crc = frameCrc({f, body}, crc_extra);
  f[body] = static_cast<std::uint8_t>(crc);
  f[body + 1] = static_cast<std::uint8_t>(crc >> 8);
  if (!sign) return;
  const std::uint64_t ts = std::max(signingTimestamp(now_unix_us), last_timestamp_ + 1);
  last_timestamp_ = ts;
  std::uint8_t* s = f + body + kCrcBytes;
  s[0] = link_id_;
  for (int i = 0; i < 6; ++i) s[1 + i] = static_cast<std::uint8_t>(ts >> (8 * i));
  const auto sig = frameSignature(*key_, {f, body + kCrcBytes + 7});
  std::memcpy(s + 7, sig.data(), sig.size());
}

// --- Parser ---

void Parser::setSigning(std::optional<SigningKey> key, bool require_signed) {
  if (key) sha256();  // fails here, not on the first frame, without SHA-256
  key_ = key;
  require_signed_ = key.has_value() && require_signed;
}

void Parser::feedBytes(std::span<const std::uint8_t> bytes, std::uint64_t now_unix_us, Sink sink,
                       void* fn) {
  while (!bytes.empty()) {
    if (pending_len_ == 0) {
      // Straight from the caller's bytes; only an incomplete last frame is copied.
      const std::size_t used = scan(bytes, now_unix_us, sink, fn);
      const auto tail = bytes.subspan(used);
      std::memcpy(pending_.data(), tail.data(), tail.size());
      pending_len_ = tail.size();
      return;
    }
    const std::size_t n = std::min(bytes.size(), pending_.size() - pending_len_);
    std::memcpy(pending_.data() + pending_len_, bytes.data(), n);
    pending_len_ += n;
    bytes = bytes.subspan(n);
    const std::size_t used = scan({pending_.data(), pending_len_}, now_unix_us, sink, fn);
    std::memmove(pending_.data(), pending_.data() + used, pending_len_ - used);
    pending_len_ -= used;
  }
}

// Returns the bytes dealt with; the rest (from a magic byte: less than one frame, or an
// unknown frame and up to 2 bytes of the next header) waits for more.
std::size_t Parser::scan(std::span<const std::uint8_t> data, std::uint64_t now_unix_us, Sink sink,
                         void* fn) {
  std::size_t i = 0;
  while (i < data.size()) {
    const std::uint8_t b = data[i];
    if (b != kMagicV2 && b != kMagicV1) {
      ++i;
      ++stats_.bytes_dropped;
      continue;
    }
    const Outcome r = frame(data.subspan(i), now_unix_us, sink, fn);
    if (r.consumed == 0) break;
    if (!r.accepted) stats_.bytes_dropped += r.consumed;
    i += r.consumed;
  }
  return i;
}

// data starts with a magic byte. Only what a CRC has confirmed is skipped as a frame: a
// frame that fails its CRC gives up just its magic byte, so that a good frame starting
// inside it (after a truncated one) is still found; a frame with a bad signature gives up
// what precedes its signature, which the CRC does not cover.
Parser::Outcome Parser::frame(std::span<const std::uint8_t> data, std::uint64_t now_unix_us,
                              Sink sink, void* fn) {
  const bool v2 = data[0] == kMagicV2;
  const std::size_t header = v2 ? kHeaderBytesV2 : kHeaderBytesV1;
  if (data.size() < header) return {};
  const std::size_t len = data[1];
  const std::uint8_t incompat = v2 ? data[2] : 0;
  if ((incompat & ~kIncompatSigned) != 0) {
    ++stats_.incompat_rejected;
    return {1, false};
  }
  const bool is_signed = (incompat & kIncompatSigned) != 0;
  const std::size_t body = header + len;
  const std::size_t total = body + kCrcBytes + (is_signed ? kSignatureBytes : 0);
  if (data.size() < total) return {};
  const auto f = data.first(total);

  const std::uint32_t msg_id =
      v2 ? static_cast<std::uint32_t>(f[7] | (f[8] << 8) | (f[9] << 16)) : f[5];
  const MessageInfo* info = findMessage(msg_id);
  if (info == nullptr) {
    // No CRC_EXTRA, so no CRC check. A MAVLink 2 frame is skipped whole when another MAVLink 2
    // header follows it (a message this codec does not know); otherwise, and for MAVLink 1
    // (whose header has nothing to check), only its magic byte is (it may be a false start).
    if (!v2) {
      ++stats_.unknown_ids;
      return {1, false};
    }
    if (data.size() < total + 3) return {};
    const bool framed = data[total] == kMagicV2 && (data[total + 2] & ~kIncompatSigned) == 0;
    ++stats_.unknown_ids;
    return {framed ? total : 1, false};
  }
  const std::uint16_t crc = frameCrc(f.first(body), info->crc_extra);
  if (f[body] != static_cast<std::uint8_t>(crc) || f[body + 1] != (crc >> 8)) {
    ++stats_.crc_errors;
    return {1, false};
  }

  Packet p;
  p.version = v2 ? 2 : 1;
  p.incompat_flags = incompat;
  p.compat_flags = v2 ? f[3] : 0;
  p.seq = v2 ? f[4] : f[2];
  p.system_id = v2 ? f[5] : f[3];
  p.component_id = v2 ? f[6] : f[4];
  p.msg_id = msg_id;
  if (is_signed) {
    const auto sig = f.subspan(body + kCrcBytes);
    p.is_signed = true;
    p.link_id = sig[0];
    p.signature_timestamp = getLe48(sig.data() + 1);
    if (key_) {
      switch (checkSignature(f, now_unix_us)) {
        case Signature::kGood:
          break;
        case Signature::kBad:
          return {body + kCrcBytes, false};
        case Signature::kRefused:
          return {total, false};
      }
    }
  } else if (require_signed_) {
    ++stats_.unsigned_rejected;
    return {total, false};
  }

  const std::size_t shown = std::max<std::size_t>(len, info->length);
  std::memcpy(payload_.data(), f.data() + header, len);
  std::memset(payload_.data() + len, 0, shown - len);
  p.payload = {payload_.data(), shown};
  ++stats_.frames_ok;
  sink(fn, p);
  return {total, true};
}

Parser::Signature Parser::checkSignature(std::span<const std::uint8_t> frame,
                                         std::uint64_t now_unix_us) {
  const auto sig = frame.last(kSignatureBytes);
  const auto expected = frameSignature(*key_, frame.first(frame.size() - 6));
  if (CRYPTO_memcmp(expected.data(), sig.data() + 7, expected.size()) != 0) {
    ++stats_.bad_signatures;
    return Signature::kBad;
  }
  const std::uint8_t system_id = frame[5], component_id = frame[6], link_id = sig[0];
  const std::uint64_t ts = getLe48(sig.data() + 1);
  local_timestamp_ = std::max(local_timestamp_, signingTimestamp(now_unix_us));

  Stream* stream = nullptr;
  for (std::size_t i = 0; i < stream_count_; ++i) {
    Stream& s = streams_[i];
    if (s.system_id == system_id && s.component_id == component_id && s.link_id == link_id) {
      stream = &s;
      break;
    }
  }
  if (stream != nullptr) {
    if (ts <= stream->timestamp) {
      ++stats_.replayed;
      return Signature::kRefused;
    }
  } else {
    if (ts + kNewStreamWindow < local_timestamp_) {
      ++stats_.replayed;
      return Signature::kRefused;
    }
    if (stream_count_ == streams_.size()) {
      ++stats_.streams_full;
      return Signature::kRefused;
    }
    stream = &streams_[stream_count_++];
    *stream = {system_id, component_id, link_id, 0};
  }
  stream->timestamp = ts;
  local_timestamp_ = std::max(local_timestamp_, ts);
  return Signature::kGood;
}

}  // namespace pingpose::mavlink

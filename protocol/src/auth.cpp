#include "pingpose/protocol/auth.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace pingpose::protocol {
namespace {

void ensureSodium() {
  static const bool ok = sodium_init() >= 0;
  if (!ok) throw std::runtime_error("libsodium initialisation failed");
}

std::string errnoText() {
  return std::strerror(errno);
}

Result<Key> parseKey(const std::string& path, const std::string& bytes) {
  Key key{};
  if (bytes.size() == kKeyBytes) {
    std::memcpy(key.data(), bytes.data(), kKeyBytes);
    return key;
  }
  std::string hex = bytes;
  while (!hex.empty() && (hex.back() == '\n' || hex.back() == '\r')) hex.pop_back();
  if (hex.size() == 2 * kKeyBytes) {
    auto decoded = fromHex(hex);
    if (decoded && decoded->size() == kKeyBytes) {
      std::memcpy(key.data(), decoded->data(), kKeyBytes);
      return key;
    }
  }
  return Result<Key>::failure("key file " + path + " has " + std::to_string(bytes.size()) +
                              " bytes; expected 32 raw bytes or 64 hex digits");
}

}  // namespace

std::string defaultKeyPath() {
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg)
    return std::string(xdg) + "/pingpose/link.key";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::string(home) + "/.config/pingpose/link.key";
  return "link.key";
}

Result<Key> loadKeyFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Result<Key>::failure("cannot open key file " + path + ": " + errnoText());
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const std::string e = errnoText();
    ::close(fd);
    return Result<Key>::failure("cannot stat key file " + path + ": " + e);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return Result<Key>::failure("key file " + path + " is not a regular file");
  }
  if (st.st_mode & (S_IRWXG | S_IRWXO)) {
    ::close(fd);
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return Result<Key>::failure("key file " + path + " has mode " + mode +
                                ": it must not be accessible by group or others (chmod 600 " +
                                path + ")");
  }
  std::string bytes;
  char buf[256];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      const std::string e = errnoText();
      ::close(fd);
      return Result<Key>::failure("cannot read key file " + path + ": " + e);
    }
    if (n == 0) break;
    bytes.append(buf, static_cast<std::size_t>(n));
    if (bytes.size() > 1024) break;
  }
  ::close(fd);
  auto key = parseKey(path, bytes);
  sodium_memzero(bytes.data(), bytes.size());
  return key;
}

Result<Key> loadOrCreateKeyFile(const std::string& path) {
  ensureSodium();
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 || errno != ENOENT) return loadKeyFile(path);

  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    const bool created = std::filesystem::create_directories(parent, ec);
    if (ec)
      return Result<Key>::failure("cannot create directory " + parent.string() + " for key file " +
                                  path + ": " + ec.message());
    // Only a directory made here is tightened: an existing one (say /tmp) is left alone.
    if (created) ::chmod(parent.c_str(), 0700);
  }
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    if (errno == EEXIST) return loadKeyFile(path);  // created concurrently by another process
    return Result<Key>::failure("cannot create key file " + path + ": " + errnoText());
  }
  Key key{};
  randombytes_buf(key.data(), key.size());
  const ssize_t n = ::write(fd, key.data(), key.size());
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  if (n != static_cast<ssize_t>(key.size()) || !synced) {
    ::unlink(path.c_str());
    return Result<Key>::failure("cannot write key file " + path);
  }
  return key;
}

std::uint64_t wallClockStamp10us() {
  using namespace std::chrono;
  // 2015-01-01T00:00:00Z in Unix seconds.
  constexpr std::int64_t kEpoch2015 = 1420070400;
  const auto us = duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
  const std::int64_t since = us - kEpoch2015 * 1000000;
  return since > 0 ? static_cast<std::uint64_t>(since / 10) : 0;
}

std::uint16_t randomSenderId() {
  ensureSodium();
  std::uint16_t id = 0;
  while (id == 0) id = static_cast<std::uint16_t>(randombytes_uniform(65536));
  return id;
}

std::uint64_t randomSessionId() {
  ensureSodium();
  std::uint64_t id = 0;
  while (id == 0) randombytes_buf(&id, sizeof id);
  return id;
}

std::string sessionIdText(std::uint64_t session_id) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(session_id));
  return buf;
}

std::array<std::uint8_t, kTagBytes> computeTag(const Key& key,
                                               std::span<const std::uint8_t> signed_bytes,
                                               std::optional<std::uint64_t> session) {
  ensureSodium();
  std::uint8_t mac[crypto_auth_hmacsha256_BYTES];
  crypto_auth_hmacsha256_state st;
  crypto_auth_hmacsha256_init(&st, key.data(), key.size());
  if (session) {
    std::uint8_t le[8];
    for (int i = 0; i < 8; ++i) le[i] = static_cast<std::uint8_t>(*session >> (8 * i));
    crypto_auth_hmacsha256_update(&st, le, sizeof le);
  }
  crypto_auth_hmacsha256_update(&st, signed_bytes.data(), signed_bytes.size());
  crypto_auth_hmacsha256_final(&st, mac);
  std::array<std::uint8_t, kTagBytes> tag{};
  std::memcpy(tag.data(), mac, kTagBytes);
  return tag;
}

Signer::Signer(const Key& key, std::uint16_t sender_id) : key_(key), sender_id_(sender_id) {
  ensureSodium();
}

std::size_t Signer::seal(const Message& message, std::uint64_t now_stamp_10us,
                         std::span<std::uint8_t> out, std::optional<std::uint64_t> bind_session) {
  const std::size_t n = sealNumbered(message, now_stamp_10us, out, sequence_, bind_session);
  if (n) ++sequence_;
  return n;
}

std::size_t Signer::sealNumbered(const Message& message, std::uint64_t now_stamp_10us,
                                 std::span<std::uint8_t> out, std::uint16_t sequence,
                                 std::optional<std::uint64_t> bind_session) {
  Header h;
  h.sender_id = sender_id_;
  h.sequence = sequence;
  h.stamp_10us = std::max(now_stamp_10us, last_stamp_ + 1) & 0xFFFFFFFFFFFFull;
  h.flags = bind_session ? kHeaderFlagBound : 0;
  const std::size_t n = encodeUnsigned(h, message, out);
  if (n == 0 || n + kTagBytes > out.size()) return 0;
  const auto tag = computeTag(key_, out.subspan(0, n), bind_session);
  std::memcpy(out.data() + n, tag.data(), kTagBytes);
  last_stamp_ = h.stamp_10us;
  return n + kTagBytes;
}

std::optional<std::string> VerifierConfig::validate() const {
  if (max_senders < 1) return "verifier.max_senders must be at least 1";
  if (!(max_new_sender_age_s == max_new_sender_age_s))
    return "verifier.max_new_sender_age_s must be a number";
  if (!(max_future_s == max_future_s)) return "verifier.max_future_s must be a number";
  return std::nullopt;
}

Verifier::Verifier(const Key& key, VerifierConfig config) : key_(key), config_(config) {
  ensureSodium();
}

Verified Verifier::open(std::span<const std::uint8_t> datagram, std::uint64_t now_stamp_10us,
                        std::optional<std::uint64_t> own_session) {
  Verified v;
  if (datagram.size() > kMaxDatagramBytes) {
    v.reason = DropReason::kTooLong;
    return v;
  }
  if (datagram.size() < kHeaderBytes + kTagBytes) {
    v.reason = DropReason::kTooShort;
    return v;
  }
  // The header is reported even for a wrong version, so the receiver can answer it.
  v.header = decodeHeader(datagram, &v.reason, /*accept_legacy=*/true);
  if (!v.header) return v;
  if (v.header->version != kProtocolVersion) {
    v.reason = DropReason::kBadVersion;
    return v;
  }
  const Header& header = *v.header;
  v.bound = header.flags & kHeaderFlagBound;
  if (v.bound && !own_session) {
    v.reason = DropReason::kBadTag;
    return v;
  }
  const auto signed_bytes = datagram.first(datagram.size() - kTagBytes);
  const auto tag =
      computeTag(key_, signed_bytes, v.bound ? own_session : std::optional<std::uint64_t>());
  if (sodium_memcmp(tag.data(), datagram.data() + signed_bytes.size(), kTagBytes) != 0) {
    v.reason = DropReason::kBadTag;
    return v;
  }
  const std::uint64_t stamp = header.stamp_10us;
  if (config_.max_future_s > 0 &&
      (static_cast<double>(stamp) - static_cast<double>(now_stamp_10us)) * 1e-5 >
          config_.max_future_s) {
    v.reason = DropReason::kFutureStamp;
    return v;
  }
  auto it = last_stamp_.find(header.sender_id);
  if (it != last_stamp_.end()) {
    if (stamp <= it->second) {
      v.reason = DropReason::kReplayed;
      return v;
    }
  } else {
    const double age_s = (static_cast<double>(now_stamp_10us) - static_cast<double>(stamp)) * 1e-5;
    if (stamp <= evicted_floor_ ||
        (config_.max_new_sender_age_s > 0 && age_s > config_.max_new_sender_age_s)) {
      v.reason = DropReason::kReplayed;
      return v;
    }
  }
  DropReason why = DropReason::kNone;
  auto decoded = decodeUnsigned(signed_bytes, &why, &v.malformed_command);
  // With the tag and the stamp both good the window advances, whether the payload parses or
  // not: an authentic datagram is never taken twice.
  if (it != last_stamp_.end()) {
    it->second = stamp;
  } else {
    if (last_stamp_.size() >= config_.max_senders) {
      auto oldest = last_stamp_.begin();
      for (auto j = last_stamp_.begin(); j != last_stamp_.end(); ++j)
        if (j->second < oldest->second) oldest = j;
      evicted_floor_ = std::max(evicted_floor_, oldest->second);
      last_stamp_.erase(oldest);
    }
    last_stamp_.emplace(header.sender_id, stamp);
  }
  if (!decoded) {
    v.reason = why;
    if (!v.malformed_command.empty()) {
      const auto payload = signed_bytes.subspan(kHeaderBytes);
      for (int i = 0; i < 4; ++i)
        v.malformed_command_id |= static_cast<std::uint32_t>(payload[static_cast<std::size_t>(i)])
                                  << (8 * i);
      v.malformed_command_kind = payload[4];
    }
    return v;
  }
  v.reason = DropReason::kNone;
  v.datagram = std::move(decoded);
  return v;
}

}  // namespace pingpose::protocol

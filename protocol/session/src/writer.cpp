#include "pingpose/session/writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "pingpose/protocol/bytes.hpp"
#include "pingpose/protocol/fragment.hpp"

namespace pingpose::session {

using protocol::ByteBuffer;
using protocol::ByteWriter;
using protocol::putLe;

namespace {

std::int64_t steadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::vector<std::uint8_t> encodeHeader(const FileHeader& h) {
  ByteBuffer b;
  b.bytes(std::span<const std::uint8_t>(kFileMagic));
  b.u16(h.version);
  const std::size_t total =
      kHeaderFixedBytes + 2 + h.writer_name.size() + h.writer_version.size() + 4;
  b.u16(static_cast<std::uint16_t>(total));
  b.u32(h.flags);
  b.u64(static_cast<std::uint64_t>(h.created_unix_us));
  b.u8(static_cast<std::uint8_t>(h.writer_name.size()));
  b.bytes(h.writer_name);
  b.u8(static_cast<std::uint8_t>(h.writer_version.size()));
  b.bytes(h.writer_version);
  b.u32(crc32(b.data));
  return b.data;
}

}  // namespace

std::optional<std::string> SessionWriterConfig::validate() const {
  if (!(flush_interval_s > 0 && flush_interval_s <= 1.0))
    return "session.flush_interval_s must be in (0, 1] s";
  if (buffer_bytes < 4096) return "session.buffer_bytes must be at least 4096";
  if (writer_name.empty() || writer_name.size() > 255)
    return "session.writer_name must have 1..255 bytes";
  if (writer_version.size() > 255) return "session.writer_version must have at most 255 bytes";
  return std::nullopt;
}

Result<std::unique_ptr<SessionWriter>> SessionWriter::create(const std::string& path,
                                                             SessionWriterConfig config) {
  using R = Result<std::unique_ptr<SessionWriter>>;
  if (auto e = config.validate()) return R::failure(*e);
  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (config.overwrite ? O_TRUNC : O_EXCL);
  const int fd = ::open(path.c_str(), flags, 0644);
  if (fd < 0) return R::failure("cannot create session file " + path + ": " + std::strerror(errno));
  FileHeader header;
  header.writer_name = config.writer_name;
  header.writer_version = config.writer_version;
  header.created_unix_us = std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
  std::unique_ptr<SessionWriter> w(new SessionWriter(fd, path, std::move(config), header));
  const auto bytes = encodeHeader(w->header_);
  {
    std::lock_guard lock(w->mutex_);
    if (!w->writeAllLocked(bytes.data(), bytes.size()))
      return R::failure("cannot write session header to " + path + ": " + *w->error_);
    w->stats_.bytes = bytes.size();
  }
  if (w->config_.background_flush) w->thread_ = std::thread([p = w.get()] { p->flushThread(); });
  return w;
}

SessionWriter::SessionWriter(int fd, std::string path, SessionWriterConfig config,
                             FileHeader header)
    : fd_(fd),
      path_(std::move(path)),
      config_(std::move(config)),
      header_(std::move(header)),
      start_steady_ns_(steadyNs()),
      flush_interval_us_(static_cast<std::uint64_t>(config_.flush_interval_s * 1e6)) {
  buffer_.reserve(config_.buffer_bytes);
}

SessionWriter::~SessionWriter() {
  close();
}

std::uint64_t SessionWriter::nowUs() const {
  return static_cast<std::uint64_t>((steadyNs() - start_steady_ns_) / 1000);
}

bool SessionWriter::writeMetadata(std::uint64_t time_us, const Metadata& metadata) {
  const std::string yaml = metadataToYaml(metadata);
  return writeRecord(RecordType::kMetadata, time_us,
                     {reinterpret_cast<const std::uint8_t*>(yaml.data()), yaml.size()});
}

bool SessionWriter::writeDatagram(std::uint64_t time_us, std::span<const std::uint8_t> datagram,
                                  const SourceAddress& from, protocol::DropReason drop) {
  std::array<std::uint8_t, kDatagramPrefixBytes> prefix{};
  ByteWriter w(prefix);
  w.u8(from.family);
  w.bytes(from.ip);
  w.u16(from.port);
  w.u8(static_cast<std::uint8_t>(drop));
  std::lock_guard lock(mutex_);
  return appendLocked(RecordType::kDatagram, time_us, {prefix, datagram});
}

bool SessionWriter::writeMessage(std::uint64_t time_us, const protocol::Message& message,
                                 const protocol::Header& header) {
  std::array<std::uint8_t, protocol::kMaxDatagramBytes> buf;
  const std::size_t n = protocol::encodeUnsigned(header, message, buf);
  std::lock_guard lock(mutex_);
  if (n == 0) {
    ++stats_.failed_records;
    error_ = "message does not encode";
    return false;
  }
  return appendLocked(RecordType::kMessage, time_us, {std::span(buf.data(), n)});
}

bool SessionWriter::writeThumbnail(std::uint64_t time_us, const protocol::Thumbnail& t) {
  // The protocol's blob layout, assembled without a temporary vector.
  std::array<std::uint8_t, 10> prefix;
  putLe(prefix.data(), t.time_us & 0xFFFFFFFFFFFFull, 6);
  putLe(prefix.data() + 6, t.width_px, 2);
  putLe(prefix.data() + 8, t.height_px, 2);
  std::lock_guard lock(mutex_);
  return appendLocked(RecordType::kThumbnail, time_us, {prefix, t.jpeg});
}

bool SessionWriter::writeConfig(std::uint64_t time_us, const protocol::ConfigText& config) {
  const auto fragments = protocol::splitBlob(protocol::ContentType::kConfig,
                                             static_cast<std::uint16_t>(config.command_id),
                                             protocol::encodeConfigBlob(config));
  if (fragments.empty()) {
    std::lock_guard lock(mutex_);
    ++stats_.failed_records;
    error_ = "config text too large";
    return false;
  }
  bool ok = true;
  for (const auto& f : fragments) ok = writeMessage(time_us, f) && ok;
  return ok;
}

bool SessionWriter::writeCommand(std::uint64_t time_us, const protocol::Command& command) {
  std::array<std::uint8_t, protocol::kMaxDatagramBytes> buf;
  const std::size_t n = protocol::encodeUnsigned({}, command, buf);
  std::lock_guard lock(mutex_);
  if (n == 0) {
    ++stats_.failed_records;
    error_ = "command does not encode";
    return false;
  }
  return appendLocked(RecordType::kCommand, time_us, {std::span(buf.data(), n)});
}

bool SessionWriter::writeCommandTimeout(std::uint64_t time_us, std::uint32_t command_id) {
  std::array<std::uint8_t, 4> b;
  putLe(b.data(), command_id, 4);
  std::lock_guard lock(mutex_);
  return appendLocked(RecordType::kCommandTimeout, time_us, {b});
}

bool SessionWriter::writeGainChange(std::uint64_t time_us, const GainChange& change) {
  std::array<std::uint8_t, kGainChangeBytes> b;
  encodeGainChange(change, b);
  std::lock_guard lock(mutex_);
  return appendLocked(RecordType::kGainChange, time_us, {b});
}

bool SessionWriter::writeNote(std::uint64_t time_us, std::string_view text) {
  return writeRecord(RecordType::kNote, time_us,
                     {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
}

bool SessionWriter::writeRecord(RecordType type, std::uint64_t time_us,
                                std::span<const std::uint8_t> payload) {
  std::lock_guard lock(mutex_);
  return appendLocked(type, time_us, {payload});
}

bool SessionWriter::appendLocked(RecordType type, std::uint64_t time_us,
                                 std::initializer_list<std::span<const std::uint8_t>> parts) {
  if (closed_ || fd_ < 0) {
    ++stats_.failed_records;
    if (!error_) error_ = "session writer is closed";
    return false;
  }
  std::size_t payload = 0;
  for (const auto& p : parts) payload += p.size();
  const std::size_t length = 9 + payload;
  if (length > kMaxRecordLength) {
    ++stats_.failed_records;
    error_ = "record too large";
    return false;
  }
  std::array<std::uint8_t, kRecordPrefixBytes> prefix;
  putLe(prefix.data(), length, 4);
  prefix[4] = static_cast<std::uint8_t>(type);
  putLe(prefix.data() + 5, time_us, 8);
  std::uint32_t crc = crc32Update(kCrc32Init, std::span(prefix).subspan(4));
  for (const auto& p : parts) crc = crc32Update(crc, p);
  std::array<std::uint8_t, 4> suffix;
  putLe(suffix.data(), crc32Final(crc), 4);

  const std::size_t total = kRecordOverheadBytes + payload;
  if (buffer_.size() + total > buffer_.capacity() && !flushLocked()) {
    ++stats_.failed_records;
    return false;
  }
  if (total > buffer_.capacity()) {
    // Larger than the whole buffer: straight to the kernel, in order.
    bool ok = writeAllLocked(prefix.data(), prefix.size());
    for (const auto& p : parts) ok = ok && writeAllLocked(p.data(), p.size());
    ok = ok && writeAllLocked(suffix.data(), suffix.size());
    if (!ok) {
      ++stats_.failed_records;
      return false;
    }
  } else {
    if (buffer_.empty()) {
      oldest_buffered_time_us_ = time_us;
      oldest_buffered_steady_ns_ = steadyNs();
    }
    buffer_.insert(buffer_.end(), prefix.begin(), prefix.end());
    for (const auto& p : parts) buffer_.insert(buffer_.end(), p.begin(), p.end());
    buffer_.insert(buffer_.end(), suffix.begin(), suffix.end());
  }
  ++stats_.records;
  stats_.bytes += total;
  if (time_us > newest_time_us_) newest_time_us_ = time_us;
  // Record-time policy: deterministic for a writer fed with stamped data.
  if (!buffer_.empty() && newest_time_us_ >= oldest_buffered_time_us_ + flush_interval_us_)
    return flushLocked();
  return true;
}

bool SessionWriter::writeAllLocked(const std::uint8_t* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      error_ = std::string("write failed: ") + std::strerror(errno);
      return false;
    }
    ++stats_.writes;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

bool SessionWriter::flushLocked() {
  if (buffer_.empty()) return true;
  const bool ok = writeAllLocked(buffer_.data(), buffer_.size());
  buffer_.clear();  // keeps the capacity: no reallocation later
  return ok;
}

bool SessionWriter::flush() {
  std::lock_guard lock(mutex_);
  if (fd_ < 0) return false;
  return flushLocked();
}

bool SessionWriter::sync() {
  std::lock_guard lock(mutex_);
  if (fd_ < 0 || !flushLocked()) return false;
  if (::fdatasync(fd_) != 0) {
    error_ = std::string("fdatasync failed: ") + std::strerror(errno);
    return false;
  }
  return true;
}

void SessionWriter::flushThread() {
  const auto interval = std::chrono::nanoseconds(flush_interval_us_ * 1000);
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    wake_.wait_for(lock, interval / 4);
    if (stopping_) break;
    if (!buffer_.empty() && steadyNs() - oldest_buffered_steady_ns_ >= interval.count() / 2)
      flushLocked();
  }
}

void SessionWriter::close() {
  {
    std::lock_guard lock(mutex_);
    if (closed_) return;
    closed_ = true;
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(mutex_);
  if (fd_ >= 0) {
    flushLocked();
    if (config_.sync_on_close) ::fdatasync(fd_);
    ::close(fd_);
    fd_ = -1;
  }
}

SessionWriterStats SessionWriter::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::optional<std::string> SessionWriter::lastError() const {
  std::lock_guard lock(mutex_);
  return error_;
}

}  // namespace pingpose::session

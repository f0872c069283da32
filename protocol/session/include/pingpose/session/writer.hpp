#pragma once
// SessionWriter: appends records to a session file (docs/session-format.md) for the ground
// station's recording and the agent's onboard log.
//
// Crash safety: records are buffered in memory and handed to the kernel with write() as soon
// as the oldest buffered record is flush_interval_s older (in record time) than the newest,
// when the buffer is full, and, from a background thread, when buffered data is
// flush_interval_s old on the wall clock (so an idle link does not hold records back). The
// page cache survives a killed process, so after kill -9 the file holds every record older
// than flush_interval_s; power loss is different: only what sync() (or close()) reached the
// disk with fdatasync is safe then.
//
// Cost: no allocation per record after construction (the buffer is reserved once; messages
// are encoded on the stack). Thread-safe: every function may be called from any thread (one
// mutex; the GUI thread may write notes while the network thread writes datagrams).
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "pingpose/common/result.hpp"
#include "pingpose/protocol/codec.hpp"
#include "pingpose/protocol/messages.hpp"
#include "pingpose/session/format.hpp"
#include "pingpose/session/records.hpp"

namespace pingpose::session {

struct SessionWriterConfig {
  std::string writer_name = "pingpose";
  std::string writer_version = "0.1.0";
  double flush_interval_s = 0.5;          // (0, 1]: at most this much is lost on kill -9
  std::size_t buffer_bytes = 256 * 1024;  // >= 4096; larger records bypass the buffer
  bool background_flush = true;           // wall-clock flushes while no records arrive
  bool overwrite = false;                 // refuse to replace an existing file when false
  bool sync_on_close = true;              // fdatasync in close()
  std::optional<std::string> validate() const;
};

struct SessionWriterStats {
  std::uint64_t records = 0;
  std::uint64_t bytes = 0;           // file size, header included
  std::uint64_t writes = 0;          // write() calls
  std::uint64_t failed_records = 0;  // not written because of an I/O error (see lastError)
};

class SessionWriter {
 public:
  // Creates the file and writes (and hands to the kernel) the header. created_unix_us is
  // taken now; session time 0 is this moment on the steady clock (see nowUs()).
  static Result<std::unique_ptr<SessionWriter>> create(const std::string& path,
                                                       SessionWriterConfig config = {});
  ~SessionWriter();  // close()
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  // Microseconds of the steady clock since create(): the time to stamp records with.
  std::uint64_t nowUs() const;
  const FileHeader& header() const { return header_; }
  const std::string& path() const { return path_; }

  // Each returns false (and counts a failed record) after an I/O error or when closed;
  // time_us is session time (nowUs() when the caller has no better receive time).
  bool writeMetadata(std::uint64_t time_us, const Metadata& metadata);
  // A datagram as received (signed, tag included) from its source; drop is the link's
  // verdict (kNone for accepted ones). Any size is stored; the reader decodes what it can.
  bool writeDatagram(std::uint64_t time_us, std::span<const std::uint8_t> datagram,
                     const SourceAddress& from,
                     protocol::DropReason drop = protocol::DropReason::kNone);
  // A message as encodeUnsigned makes it (header fields the caller does not know stay 0):
  // the onboard log's states/events/heartbeats and a recorder that sees decoded messages.
  bool writeMessage(std::uint64_t time_us, const protocol::Message& message,
                    const protocol::Header& header = {});
  bool writeThumbnail(std::uint64_t time_us, const protocol::Thumbnail& thumbnail);
  // The agent's configuration text, as the fragment messages the link sends it in (so the
  // reader has one path for it); allocates, meant for rare records.
  bool writeConfig(std::uint64_t time_us, const protocol::ConfigText& config);
  bool writeCommand(std::uint64_t time_us, const protocol::Command& command);
  bool writeCommandTimeout(std::uint64_t time_us, std::uint32_t command_id);
  bool writeGainChange(std::uint64_t time_us, const GainChange& change);
  bool writeNote(std::uint64_t time_us, std::string_view text);
  // Any record (also types this version does not know); payload at most kMaxRecordLength - 9.
  bool writeRecord(RecordType type, std::uint64_t time_us, std::span<const std::uint8_t> payload);

  // Hands buffered records to the kernel now; false on an I/O error.
  bool flush();
  // flush() and fdatasync(): survives power loss once it returns true.
  bool sync();
  // Flushes, optionally syncs, stops the flush thread, closes the file. Idempotent.
  void close();

  SessionWriterStats stats() const;
  std::optional<std::string> lastError() const;

 private:
  SessionWriter(int fd, std::string path, SessionWriterConfig config, FileHeader header);
  bool appendLocked(RecordType type, std::uint64_t time_us,
                    std::initializer_list<std::span<const std::uint8_t>> parts);
  bool flushLocked();
  bool writeAllLocked(const std::uint8_t* data, std::size_t size);
  void flushThread();

  int fd_ = -1;
  std::string path_;
  SessionWriterConfig config_;
  FileHeader header_;
  std::int64_t start_steady_ns_ = 0;
  std::uint64_t flush_interval_us_ = 500000;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<std::uint8_t> buffer_;  // capacity reserved once; size() is the buffered bytes
  std::uint64_t oldest_buffered_time_us_ = 0;
  std::uint64_t newest_time_us_ = 0;
  std::int64_t oldest_buffered_steady_ns_ = 0;
  bool stopping_ = false;
  bool closed_ = false;
  SessionWriterStats stats_;
  std::optional<std::string> error_;
  std::thread thread_;
};

}  // namespace pingpose::session

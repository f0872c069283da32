#pragma once
// SessionReader: opens a session file (docs/session-format.md), validates every record and
// builds a time-ordered index on open, for replay (seeking by time, event lookup) and export.
//
// Damage is reported, never fatal: a bad record at the end ("truncated tail at offset N
// (M bytes)", what a kill -9 mid-write leaves) stops reading with everything before it kept;
// a bad record in the middle is skipped by scanning forward for the next record whose length
// and CRC check out ("corrupt region at offset N (M bytes skipped)"). Any input bytes are
// safe: nothing is read outside the file.
//
// The file is memory-mapped read-only; a file that another process truncates while it is
// open is outside the contract (SIGBUS), appending is fine (the reader sees the size it had
// at open()).
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "pingpose/common/result.hpp"
#include "pingpose/protocol/messages.hpp"
#include "pingpose/session/format.hpp"
#include "pingpose/session/records.hpp"

namespace pingpose::session {

struct ReadIssue {
  enum class Kind { kTruncatedTail, kCorruptRegion, kUndecodable };
  Kind kind = Kind::kTruncatedTail;
  std::uint64_t offset = 0;  // byte offset in the file
  std::uint64_t bytes = 0;   // bytes lost (tail, skipped region, or the record's size)
  std::string message;       // e.g. "truncated tail at offset 4711 (12 bytes)"
};

// One valid record, in file order (index) or time order (the reader's record list).
struct RecordView {
  RecordType type = RecordType::kMetadata;  // may be a value this version does not know
  std::uint64_t time_us = 0;                // session time
  std::uint64_t offset = 0;                 // of the record's length field
  std::span<const std::uint8_t> payload;    // valid while the reader lives
};

// What replay and export see: records decoded into the streams of a session.
enum class ItemKind : std::uint8_t {
  kState,
  kEvent,
  kHeartbeat,
  kThumbnail,
  kConfig,   // the agent's configuration text (get_config reply)
  kCommand,  // sent by the recorder's ground station
  kAck,
  kCommandTimeout,  // the ground station gave up on a command
  kGainChange,
  kNote,
  kMetadata,
  kLinkStats,  // the agent's link counters (1 Hz)
  kAutopilot,  // the vehicle's autopilot status (vehicles with one)
};
inline constexpr int kItemKindCount = 13;
const char* toString(ItemKind kind);

struct CommandTimeout {
  std::uint32_t command_id = 0;
};
struct Note {
  std::string text;
};

using ItemValue =
    std::variant<protocol::StateMessage, protocol::Event, protocol::Heartbeat, protocol::Thumbnail,
                 protocol::ConfigText, protocol::Command, protocol::Ack, CommandTimeout, GainChange,
                 Note, Metadata, protocol::LinkStats,
                 protocol::AutopilotStatus>;  // order of ItemKind

struct Item {
  ItemKind kind = ItemKind::kState;
  std::uint64_t time_us = 0;  // session time of the record (the receive or write time)
  ItemValue value;
  std::optional<SourceAddress> source;  // for received datagrams
};

class SessionReader {
 public:
  // Opens and indexes the file. Fails only if it cannot be read or its header is not a valid
  // session header of a version this reader knows; damage after the header is in issues().
  static Result<std::shared_ptr<const SessionReader>> open(const std::string& path);
  // The same on bytes in memory (tests, fuzzing).
  static Result<std::shared_ptr<const SessionReader>> fromBytes(std::vector<std::uint8_t> bytes);
  ~SessionReader();
  SessionReader(const SessionReader&) = delete;
  SessionReader& operator=(const SessionReader&) = delete;

  const FileHeader& header() const { return header_; }
  std::uint64_t fileBytes() const { return size_; }
  const std::vector<ReadIssue>& issues() const { return issues_; }
  bool clean() const { return issues_.empty(); }

  // Valid records sorted by time (stable: file order among equal times).
  std::size_t recordCount() const { return records_.size(); }
  RecordView record(std::size_t index) const;
  // First record with time_us >= t (recordCount() if none).
  std::size_t seekRecord(std::uint64_t time_us) const;

  // Session time span of the records (0, 0 when empty).
  std::uint64_t startUs() const;
  std::uint64_t endUs() const;

  // Items (decoded streams) sorted by time. Thumbnails sent as fragments appear once, at the
  // time of the fragment that completed them; datagrams the link dropped are not items.
  std::size_t itemCount() const { return items_.size(); }
  ItemKind itemKind(std::size_t index) const { return items_[index].kind; }
  std::uint64_t itemTimeUs(std::size_t index) const { return items_[index].time_us; }
  // Decodes item index (it was decodable at open, so this fails only for out-of-range).
  std::optional<Item> item(std::size_t index) const;
  // First item with time_us >= t (itemCount() if none).
  std::size_t seekItem(std::uint64_t time_us) const;
  // Indices of the items of one kind, in time order.
  const std::vector<std::size_t>& itemsOf(ItemKind kind) const {
    return by_kind_[static_cast<int>(kind)];
  }
  std::size_t countOf(ItemKind kind) const { return itemsOf(kind).size(); }
  // The last item of kind at or before t (replay: "the state shown at t").
  std::optional<std::size_t> latestOf(ItemKind kind, std::uint64_t time_us) const;

  // Event lookup: event item indices with time in [from_us, to_us] and severity >= min.
  std::vector<std::size_t> eventsBetween(std::uint64_t from_us, std::uint64_t to_us,
                                         protocol::Severity min = protocol::Severity::kDebug) const;
  // The first event after t / the last one before t (jump to next/previous event).
  std::optional<std::size_t> nextEvent(std::uint64_t after_us) const;
  std::optional<std::size_t> previousEvent(std::uint64_t before_us) const;

  // All metadata records merged in time order (later values replace earlier ones).
  const Metadata& metadata() const { return metadata_; }

 private:
  SessionReader() = default;
  static Result<std::shared_ptr<const SessionReader>> build(std::unique_ptr<SessionReader> r);
  void scanRecords();
  void indexItems();

  struct RecordRef {
    std::uint64_t offset;
    std::uint64_t time_us;
    std::uint32_t payload_bytes;
    std::uint8_t type;
  };
  struct ItemRef {
    ItemKind kind;
    std::uint64_t time_us;
    std::uint32_t record;         // index into records_, or into fragment_groups_
    bool from_fragments = false;  // a blob reassembled from fragment records
  };
  std::optional<Item> decodeRecordItem(const ItemRef& ref) const;
  std::optional<std::vector<std::uint8_t>> reassemble(std::uint32_t group) const;

  const std::uint8_t* data_ = nullptr;
  std::uint64_t size_ = 0;
  void* mapping_ = nullptr;          // mmap'd file, or
  std::vector<std::uint8_t> owned_;  // bytes given to fromBytes
  std::uint64_t first_record_offset_ = 0;
  FileHeader header_;
  std::vector<ReadIssue> issues_;
  std::vector<RecordRef> records_;
  std::vector<ItemRef> items_;
  std::vector<std::vector<std::uint32_t>> fragment_groups_;  // record indices, by offset
  std::array<std::vector<std::size_t>, kItemKindCount> by_kind_;
  Metadata metadata_;
};

}  // namespace pingpose::session

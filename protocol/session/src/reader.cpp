#include "pingpose/session/reader.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>

#include "pingpose/protocol/bytes.hpp"
#include "pingpose/protocol/codec.hpp"
#include "pingpose/protocol/fragment.hpp"

namespace pingpose::session {

using protocol::ByteReader;
using protocol::getLe;

namespace pp = pingpose::protocol;

const char* toString(ItemKind kind) {
  switch (kind) {
    case ItemKind::kState:
      return "state";
    case ItemKind::kEvent:
      return "event";
    case ItemKind::kHeartbeat:
      return "heartbeat";
    case ItemKind::kThumbnail:
      return "thumbnail";
    case ItemKind::kConfig:
      return "config";
    case ItemKind::kCommand:
      return "command";
    case ItemKind::kAck:
      return "ack";
    case ItemKind::kCommandTimeout:
      return "command_timeout";
    case ItemKind::kGainChange:
      return "gain_change";
    case ItemKind::kNote:
      return "note";
    case ItemKind::kMetadata:
      return "metadata";
    case ItemKind::kLinkStats:
      return "link_stats";
    case ItemKind::kAutopilot:
      return "autopilot";
  }
  return "unknown";
}

namespace {

std::string hexOffset(std::uint64_t offset, std::uint64_t bytes, const char* what) {
  return std::string(what) + " at offset " + std::to_string(offset) + " (" + std::to_string(bytes) +
         " bytes)";
}

// The message inside a kDatagram / kMessage / kCommand payload; the source for datagrams.
struct Unwrapped {
  std::optional<pp::Datagram> datagram;
  std::optional<SourceAddress> source;
  bool dropped = false;  // a datagram the link rejected: kept in the file, not an item
};

Unwrapped unwrap(RecordType type, std::span<const std::uint8_t> payload) {
  Unwrapped u;
  if (type == RecordType::kDatagram) {
    if (payload.size() < kDatagramPrefixBytes) return u;
    ByteReader r(payload);
    SourceAddress a;
    a.family = r.u8();
    auto ip = r.bytes(16);
    std::copy(ip.begin(), ip.end(), a.ip.begin());
    a.port = r.u16();
    const std::uint8_t drop = r.u8();
    u.source = a;
    if (drop != 0) {
      u.dropped = true;
      return u;
    }
    auto wire = payload.subspan(kDatagramPrefixBytes);
    if (wire.size() < pp::kHeaderBytes + pp::kTagBytes) return u;
    u.datagram =
        pp::decodeUnsigned(wire.first(wire.size() - pp::kTagBytes), nullptr, nullptr, true);
  } else {
    u.datagram = pp::decodeUnsigned(payload, nullptr, nullptr, true);
  }
  return u;
}

std::optional<ItemKind> kindOfMessage(const pp::Message& m) {
  switch (pp::messageType(m)) {
    case pp::MessageType::kState:
      return ItemKind::kState;
    case pp::MessageType::kEvent:
      return ItemKind::kEvent;
    case pp::MessageType::kHeartbeat:
      return ItemKind::kHeartbeat;
    case pp::MessageType::kCommand:
      return ItemKind::kCommand;
    case pp::MessageType::kAck:
      return ItemKind::kAck;
    case pp::MessageType::kLinkStats:
      return ItemKind::kLinkStats;
    case pp::MessageType::kAutopilotStatus:
      return ItemKind::kAutopilot;
    case pp::MessageType::kFragment:
    case pp::MessageType::kNotice:
      return std::nullopt;
  }
  return std::nullopt;
}

pp::Reassembler::Clock::time_point fakeTime(std::uint64_t time_us) {
  return pp::Reassembler::Clock::time_point(std::chrono::microseconds(time_us));
}

}  // namespace

Result<std::shared_ptr<const SessionReader>> SessionReader::open(const std::string& path) {
  using R = Result<std::shared_ptr<const SessionReader>>;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return R::failure("cannot open " + path + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const std::string e = std::strerror(errno);
    ::close(fd);
    return R::failure("cannot stat " + path + ": " + e);
  }
  std::unique_ptr<SessionReader> r(new SessionReader());
  r->size_ = static_cast<std::uint64_t>(st.st_size);
  if (r->size_ > 0) {
    void* m = ::mmap(nullptr, r->size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (m == MAP_FAILED) {
      const std::string e = std::strerror(errno);
      ::close(fd);
      return R::failure("cannot map " + path + ": " + e);
    }
    r->mapping_ = m;
    r->data_ = static_cast<const std::uint8_t*>(m);
  }
  ::close(fd);
  auto built = build(std::move(r));
  if (!built) return R::failure(path + ": " + built.error());
  return built;
}

Result<std::shared_ptr<const SessionReader>> SessionReader::fromBytes(
    std::vector<std::uint8_t> bytes) {
  std::unique_ptr<SessionReader> r(new SessionReader());
  r->owned_ = std::move(bytes);
  r->data_ = r->owned_.data();
  r->size_ = r->owned_.size();
  return build(std::move(r));
}

SessionReader::~SessionReader() {
  if (mapping_) ::munmap(mapping_, size_);
}

Result<std::shared_ptr<const SessionReader>> SessionReader::build(
    std::unique_ptr<SessionReader> r) {
  using R = Result<std::shared_ptr<const SessionReader>>;
  const std::span<const std::uint8_t> all(r->data_, r->size_);
  if (all.size() < kFileMagic.size() ||
      !std::equal(kFileMagic.begin(), kFileMagic.end(), all.begin()))
    return R::failure("not a pingpose session file (bad magic)");
  // Through the header size field, so that a short header can say how short it is.
  if (all.size() < kFileMagic.size() + 4)
    return R::failure("session header is truncated (" + std::to_string(all.size()) + " bytes)");
  // Reads past a short file give 0 (ByteReader); header_bytes <= size is checked below.
  ByteReader h(all.subspan(kFileMagic.size()));
  r->header_.version = h.u16();
  const std::uint16_t header_bytes = h.u16();
  r->header_.flags = h.u32();
  r->header_.created_unix_us = static_cast<std::int64_t>(h.u64());
  if (r->header_.version != kFormatVersion)
    return R::failure("session format version " + std::to_string(r->header_.version) +
                      " is not supported (this reader knows " + std::to_string(kFormatVersion) +
                      ")");
  constexpr std::size_t kMinHeaderBytes = kHeaderFixedBytes + 2 + 4;
  if (header_bytes < kMinHeaderBytes)
    return R::failure("session header size " + std::to_string(header_bytes) +
                      " is below the minimum of " + std::to_string(kMinHeaderBytes) + " bytes");
  if (header_bytes > all.size())
    return R::failure("session header is truncated (" + std::to_string(all.size()) + " of " +
                      std::to_string(header_bytes) + " bytes)");
  const auto header_span = all.first(header_bytes);
  if (crc32(header_span.first(header_bytes - 4)) != getLe(header_span.data() + header_bytes - 4, 4))
    return R::failure("session header CRC mismatch");
  ByteReader s(header_span.subspan(kHeaderFixedBytes, header_bytes - kHeaderFixedBytes - 4));
  auto name = s.bytes(s.u8());
  auto version = s.bytes(s.u8());
  if (!s.ok())
    return R::failure("session header is malformed (writer name and version overrun its " +
                      std::to_string(header_bytes) + " bytes)");
  r->header_.writer_name.assign(name.begin(), name.end());
  r->header_.writer_version.assign(version.begin(), version.end());
  r->first_record_offset_ = header_bytes;
  r->scanRecords();
  r->indexItems();
  return std::shared_ptr<const SessionReader>(std::move(r));
}

void SessionReader::scanRecords() {
  // A candidate record at off is valid when its length is in range, it fits in the file and
  // its CRC matches.
  auto validAt = [&](std::uint64_t off) -> bool {
    if (size_ - off < kRecordOverheadBytes) return false;
    const std::uint64_t length = getLe(data_ + off, 4);
    if (length < 9 || length > kMaxRecordLength || length + 8 > size_ - off) return false;
    const std::uint32_t stored = static_cast<std::uint32_t>(getLe(data_ + off + 4 + length, 4));
    return crc32({data_ + off + 4, length}) == stored;
  };
  std::uint64_t off = first_record_offset_;
  while (off < size_) {
    if (validAt(off)) {
      const std::uint64_t length = getLe(data_ + off, 4);
      records_.push_back(
          {off, getLe(data_ + off + 5, 8), static_cast<std::uint32_t>(length - 9), data_[off + 4]});
      off += 8 + length;
      continue;
    }
    // Resynchronise: the next offset where a whole record checks out. The length bound makes
    // most candidates fail before any CRC is computed.
    // Candidates must also carry a known type and a time within a day of the last good
    // record, so that a long stretch of garbage costs a few CRCs, not one per byte.
    const std::uint64_t last_time = records_.empty() ? 0 : records_.back().time_us;
    auto plausible = [&](std::uint64_t at) {
      if (size_ - at < kRecordOverheadBytes) return false;
      const std::uint8_t type = data_[at + 4];
      if (type == 0 || type > kMaxKnownRecordType) return false;
      const std::uint64_t t = getLe(data_ + at + 5, 8);
      constexpr std::uint64_t kDayUs = 86400ull * 1000000ull;
      return t + kDayUs >= last_time && t <= last_time + kDayUs;
    };
    std::uint64_t next = off + 1;
    while (next < size_ && !(plausible(next) && validAt(next))) ++next;
    if (next >= size_) {
      issues_.push_back({ReadIssue::Kind::kTruncatedTail, off, size_ - off,
                         hexOffset(off, size_ - off, "truncated tail")});
      break;
    }
    issues_.push_back({ReadIssue::Kind::kCorruptRegion, off, next - off,
                       hexOffset(off, next - off, "corrupt region") + " skipped"});
    off = next;
  }
  std::stable_sort(records_.begin(), records_.end(),
                   [](const RecordRef& a, const RecordRef& b) { return a.time_us < b.time_us; });
}

RecordView SessionReader::record(std::size_t index) const {
  const RecordRef& r = records_.at(index);
  return {static_cast<RecordType>(r.type),
          r.time_us,
          r.offset,
          {data_ + r.offset + kRecordPrefixBytes, r.payload_bytes}};
}

std::size_t SessionReader::seekRecord(std::uint64_t time_us) const {
  return static_cast<std::size_t>(
      std::lower_bound(records_.begin(), records_.end(), time_us,
                       [](const RecordRef& r, std::uint64_t t) { return r.time_us < t; }) -
      records_.begin());
}

std::uint64_t SessionReader::startUs() const {
  return records_.empty() ? 0 : records_.front().time_us;
}
std::uint64_t SessionReader::endUs() const {
  return records_.empty() ? 0 : records_.back().time_us;
}

void SessionReader::indexItems() {
  // Fragments are grouped per (sender, content) transfer, as the link's reassembler does; a
  // group becomes an item when its transfer completes.
  pp::Reassembler reassembler(std::chrono::milliseconds(2000));
  std::map<std::pair<std::uint16_t, std::uint8_t>,
           std::pair<std::uint16_t, std::vector<std::uint32_t>>>
      open_groups;
  auto undecodable = [&](std::size_t i) {
    const RecordRef& r = records_[i];
    issues_.push_back({ReadIssue::Kind::kUndecodable, r.offset,
                       r.payload_bytes + kRecordOverheadBytes,
                       std::string("undecodable ") + toString(static_cast<RecordType>(r.type)) +
                           " record at offset " + std::to_string(r.offset)});
  };
  for (std::size_t i = 0; i < records_.size(); ++i) {
    const RecordView v = record(i);
    const auto index = static_cast<std::uint32_t>(i);
    switch (v.type) {
      case RecordType::kMetadata: {
        auto m =
            metadataFromYaml({reinterpret_cast<const char*>(v.payload.data()), v.payload.size()});
        if (!m) {
          undecodable(i);
          break;
        }
        for (auto& [k, val] : *m) metadata_[k] = val;
        items_.push_back({ItemKind::kMetadata, v.time_us, index});
        break;
      }
      case RecordType::kDatagram:
      case RecordType::kMessage:
      case RecordType::kCommand: {
        Unwrapped u = unwrap(v.type, v.payload);
        if (u.dropped) break;
        if (!u.datagram) {
          undecodable(i);
          break;
        }
        const pp::Message& m = u.datagram->message;
        if (v.type == RecordType::kCommand && !std::holds_alternative<pp::Command>(m)) {
          undecodable(i);
          break;
        }
        if (auto kind = kindOfMessage(m)) {
          items_.push_back({*kind, v.time_us, index});
          break;
        }
        const auto& f = std::get<pp::Fragment>(m);
        const auto key =
            std::make_pair(u.datagram->header.sender_id, static_cast<std::uint8_t>(f.content));
        auto& group = open_groups[key];
        if (group.second.empty() || group.first != f.transfer_id) {
          group.first = f.transfer_id;
          group.second.clear();
        }
        group.second.push_back(index);
        auto blob = reassembler.add(key.first, f, fakeTime(v.time_us));
        if (!blob) break;
        if (f.content == pp::ContentType::kSchema) {  // not a session item: the schema is static
          group.second.clear();
          break;
        }
        const bool ok = f.content == pp::ContentType::kThumbnail
                            ? pp::decodeThumbnailBlob(*blob).has_value()
                            : pp::decodeConfigBlob(*blob).has_value();
        if (ok) {
          fragment_groups_.push_back(std::move(group.second));
          items_.push_back(
              {f.content == pp::ContentType::kThumbnail ? ItemKind::kThumbnail : ItemKind::kConfig,
               v.time_us, static_cast<std::uint32_t>(fragment_groups_.size() - 1), true});
        }
        group.second.clear();
        break;
      }
      case RecordType::kThumbnail:
        if (pp::decodeThumbnailBlob(v.payload))
          items_.push_back({ItemKind::kThumbnail, v.time_us, index});
        else
          undecodable(i);
        break;
      case RecordType::kCommandTimeout:
        if (v.payload.size() == 4)
          items_.push_back({ItemKind::kCommandTimeout, v.time_us, index});
        else
          undecodable(i);
        break;
      case RecordType::kGainChange:
        if (decodeGainChange(v.payload))
          items_.push_back({ItemKind::kGainChange, v.time_us, index});
        else
          undecodable(i);
        break;
      case RecordType::kNote:
        items_.push_back({ItemKind::kNote, v.time_us, index});
        break;
      default:
        break;  // a record type of a later version: kept as a record, not an item
    }
  }
  // Records are already in time order; items inherit it (a reassembled blob takes the time of
  // its last fragment, which is in order too).
  for (std::size_t i = 0; i < items_.size(); ++i)
    by_kind_[static_cast<int>(items_[i].kind)].push_back(i);
}

std::optional<std::vector<std::uint8_t>> SessionReader::reassemble(std::uint32_t group) const {
  pp::Reassembler reassembler(std::chrono::hours(1));
  for (std::uint32_t ri : fragment_groups_.at(group)) {
    const RecordView v = record(ri);
    Unwrapped u = unwrap(v.type, v.payload);
    if (!u.datagram) continue;
    if (auto* f = std::get_if<pp::Fragment>(&u.datagram->message)) {
      auto blob = reassembler.add(u.datagram->header.sender_id, *f, fakeTime(0));
      if (blob) return blob;
    }
  }
  return std::nullopt;
}

std::optional<Item> SessionReader::item(std::size_t index) const {
  if (index >= items_.size()) return std::nullopt;
  const ItemRef& ref = items_[index];
  if (ref.from_fragments) {
    auto blob = reassemble(ref.record);
    if (!blob) return std::nullopt;
    Item it{ref.kind, ref.time_us, pp::Heartbeat{}, std::nullopt};
    if (ref.kind == ItemKind::kThumbnail) {
      auto t = pp::decodeThumbnailBlob(*blob);
      if (!t) return std::nullopt;
      it.value = std::move(*t);
    } else {
      auto c = pp::decodeConfigBlob(*blob);
      if (!c) return std::nullopt;
      it.value = std::move(*c);
    }
    const RecordView last = record(fragment_groups_[ref.record].back());
    if (last.type == RecordType::kDatagram) it.source = unwrap(last.type, last.payload).source;
    return it;
  }
  return decodeRecordItem(ref);
}

std::optional<Item> SessionReader::decodeRecordItem(const ItemRef& ref) const {
  const RecordView v = record(ref.record);
  Item it{ref.kind, ref.time_us, pp::Heartbeat{}, std::nullopt};
  switch (v.type) {
    case RecordType::kMetadata: {
      auto m =
          metadataFromYaml({reinterpret_cast<const char*>(v.payload.data()), v.payload.size()});
      if (!m) return std::nullopt;
      it.value = std::move(*m);
      return it;
    }
    case RecordType::kDatagram:
    case RecordType::kMessage:
    case RecordType::kCommand: {
      Unwrapped u = unwrap(v.type, v.payload);
      if (!u.datagram) return std::nullopt;
      it.source = u.source;
      std::visit(
          [&](auto&& m) {
            using T = std::decay_t<decltype(m)>;
            if constexpr (!std::is_same_v<T, pp::Fragment> && !std::is_same_v<T, pp::Notice>)
              it.value = std::move(m);
          },
          std::move(u.datagram->message));
      return it;
    }
    case RecordType::kThumbnail: {
      auto t = pp::decodeThumbnailBlob(v.payload);
      if (!t) return std::nullopt;
      it.value = std::move(*t);
      return it;
    }
    case RecordType::kCommandTimeout:
      it.value = CommandTimeout{static_cast<std::uint32_t>(getLe(v.payload.data(), 4))};
      return it;
    case RecordType::kGainChange: {
      auto g = decodeGainChange(v.payload);
      if (!g) return std::nullopt;
      it.value = *g;
      return it;
    }
    case RecordType::kNote:
      it.value =
          Note{std::string(reinterpret_cast<const char*>(v.payload.data()), v.payload.size())};
      return it;
  }
  return std::nullopt;
}

std::size_t SessionReader::seekItem(std::uint64_t time_us) const {
  return static_cast<std::size_t>(
      std::lower_bound(items_.begin(), items_.end(), time_us,
                       [](const ItemRef& r, std::uint64_t t) { return r.time_us < t; }) -
      items_.begin());
}

std::optional<std::size_t> SessionReader::latestOf(ItemKind kind, std::uint64_t time_us) const {
  const auto& v = itemsOf(kind);
  auto it = std::upper_bound(v.begin(), v.end(), time_us,
                             [&](std::uint64_t t, std::size_t i) { return t < items_[i].time_us; });
  if (it == v.begin()) return std::nullopt;
  return *(it - 1);
}

std::vector<std::size_t> SessionReader::eventsBetween(std::uint64_t from_us, std::uint64_t to_us,
                                                      pp::Severity min) const {
  std::vector<std::size_t> out;
  const auto& v = itemsOf(ItemKind::kEvent);
  auto it = std::lower_bound(v.begin(), v.end(), from_us,
                             [&](std::size_t i, std::uint64_t t) { return items_[i].time_us < t; });
  for (; it != v.end() && items_[*it].time_us <= to_us; ++it) {
    if (min == pp::Severity::kDebug) {
      out.push_back(*it);
      continue;
    }
    auto e = item(*it);
    if (e && static_cast<int>(std::get<pp::Event>(e->value).severity) >= static_cast<int>(min))
      out.push_back(*it);
  }
  return out;
}

std::optional<std::size_t> SessionReader::nextEvent(std::uint64_t after_us) const {
  const auto& v = itemsOf(ItemKind::kEvent);
  auto it = std::upper_bound(v.begin(), v.end(), after_us,
                             [&](std::uint64_t t, std::size_t i) { return t < items_[i].time_us; });
  if (it == v.end()) return std::nullopt;
  return *it;
}

std::optional<std::size_t> SessionReader::previousEvent(std::uint64_t before_us) const {
  const auto& v = itemsOf(ItemKind::kEvent);
  auto it = std::lower_bound(v.begin(), v.end(), before_us,
                             [&](std::size_t i, std::uint64_t t) { return items_[i].time_us < t; });
  if (it == v.begin()) return std::nullopt;
  return *(it - 1);
}

}  // namespace pingpose::session

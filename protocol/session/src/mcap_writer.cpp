#include "mcap_writer.hpp"

#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "pingpose/session/format.hpp"

namespace pingpose::session {

namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

void str(ByteBuffer& b, std::string_view s) {
  b.u32(static_cast<std::uint32_t>(s.size()));
  b.bytes(s);
}

// Starts a record: opcode and a length placeholder patched by endRecord.
std::size_t beginRecord(ByteBuffer& b, std::uint8_t op) {
  b.u8(op);
  const std::size_t at = b.size();
  b.u64(0);
  return at;
}
void endRecord(ByteBuffer& b, std::size_t at) {
  b.patchU64(at, b.size() - at - 8);
}

void stringMap(ByteBuffer& b, const std::map<std::string, std::string>& m) {
  const std::size_t at = b.size();
  b.u32(0);
  for (const auto& [k, v] : m) {
    str(b, k);
    str(b, v);
  }
  b.patchU32(at, static_cast<std::uint32_t>(b.size() - at - 4));
}

}  // namespace

McapWriter::McapWriter(std::size_t chunk_bytes, int zstd_level)
    : chunk_bytes_(chunk_bytes), zstd_level_(zstd_level), data_crc_(kCrc32Init) {
  chunk_.data.reserve(chunk_bytes_ + (64 << 10));
}

McapWriter::~McapWriter() {
  abandon();
  if (cctx_) ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(cctx_));
}

std::optional<std::string> McapWriter::open(const std::string& path, const std::string& library) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) return "cannot create " + path + ": " + std::strerror(errno);
  cctx_ = ZSTD_createCCtx();
  write(kMagic);
  ByteBuffer h;
  const std::size_t at = beginRecord(h, kHeader);
  str(h, "");  // no well-known profile fits JSON messages
  str(h, library);
  endRecord(h, at);
  write(h.data);
  if (!error_.empty()) return error_;
  return std::nullopt;
}

void McapWriter::write(std::span<const std::uint8_t> bytes) {
  if (!file_ || !error_.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    error_ = std::string("write failed: ") + std::strerror(errno);
  if (in_data_section_) data_crc_ = crc32Update(data_crc_, bytes);
  position_ += bytes.size();
}

std::uint16_t McapWriter::addSchema(std::string name, std::string encoding, std::string data) {
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);  // 0 means "no schema"
  schemas_.push_back({id, std::move(name), std::move(encoding), std::move(data)});
  schema_written_.push_back(false);
  return id;
}

std::uint16_t McapWriter::addChannel(std::uint16_t schema_id, std::string topic,
                                     std::string encoding) {
  const auto id = static_cast<std::uint16_t>(channels_.size() + 1);
  channels_.push_back({id, schema_id, std::move(topic), std::move(encoding)});
  return id;
}

void McapWriter::schemaRecord(ByteBuffer& b, const Schema& s) {
  const std::size_t at = beginRecord(b, kSchema);
  b.u16(s.id);
  str(b, s.name);
  str(b, s.encoding);
  str(b, s.data);  // uint32 length-prefixed bytes: the same layout as a string
  endRecord(b, at);
}

void McapWriter::channelRecord(ByteBuffer& b, const Channel& c) {
  const std::size_t at = beginRecord(b, kChannel);
  b.u16(c.id);
  b.u16(c.schema_id);
  str(b, c.topic);
  str(b, c.encoding);
  stringMap(b, {});
  endRecord(b, at);
}

void McapWriter::addMessage(std::uint16_t channel_id, std::uint64_t log_time_ns,
                            std::uint64_t publish_time_ns, std::span<const std::uint8_t> data) {
  Channel& c = channels_.at(channel_id - 1);
  if (!c.written) {
    // Schema and Channel go into the chunk that first uses them, so a chunk-by-chunk reader
    // always has them before the messages.
    if (c.schema_id != 0 && !schema_written_[c.schema_id - 1]) {
      schemaRecord(chunk_, schemas_[c.schema_id - 1]);
      schema_written_[c.schema_id - 1] = true;
    }
    channelRecord(chunk_, c);
    c.written = true;
  }
  const std::uint64_t offset = chunk_.size();
  chunk_.u8(kMessage);
  chunk_.u64(2 + 4 + 8 + 8 + data.size());
  chunk_.u16(c.id);
  chunk_.u32(c.sequence++);
  chunk_.u64(log_time_ns);
  chunk_.u64(publish_time_ns);
  chunk_.bytes(data);
  chunk_index_[c.id].emplace_back(log_time_ns, offset);
  if (!chunk_has_messages_) {
    chunk_start_ = chunk_end_ = log_time_ns;
    chunk_has_messages_ = true;
  }
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  if (message_count_ == 0) start_time_ = end_time_ = log_time_ns;
  start_time_ = std::min(start_time_, log_time_ns);
  end_time_ = std::max(end_time_, log_time_ns);
  ++message_count_;
  ++c.count;
  if (chunk_.size() >= chunk_bytes_) finishChunk();
}

void McapWriter::finishChunk() {
  if (chunk_.size() == 0) return;
  auto* cctx = static_cast<ZSTD_CCtx*>(cctx_);
  compressed_.resize(ZSTD_compressBound(chunk_.size()));
  const std::size_t n = ZSTD_compressCCtx(cctx, compressed_.data(), compressed_.size(),
                                          chunk_.data.data(), chunk_.size(), zstd_level_);
  if (ZSTD_isError(n)) {
    error_ = std::string("zstd: ") + ZSTD_getErrorName(n);
    return;
  }
  ChunkIndex ci{};
  ci.start_time = chunk_has_messages_ ? chunk_start_ : 0;
  ci.end_time = chunk_has_messages_ ? chunk_end_ : 0;
  ci.offset = position_;
  ci.compressed_size = n;
  ci.uncompressed_size = chunk_.size();

  ByteBuffer b;
  b.data.reserve(n + 64);
  const std::size_t at = beginRecord(b, kChunk);
  b.u64(ci.start_time);
  b.u64(ci.end_time);
  b.u64(chunk_.size());
  b.u32(crc32(chunk_.data));
  str(b, "zstd");
  b.u64(n);
  b.bytes(std::span<const std::uint8_t>(compressed_.data(), n));
  endRecord(b, at);
  ci.length = b.size();
  write(b.data);

  const std::uint64_t index_start = position_;
  for (auto& [channel, entries] : chunk_index_) {
    std::stable_sort(entries.begin(), entries.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    ByteBuffer m;
    const std::size_t mat = beginRecord(m, kMessageIndex);
    m.u16(channel);
    m.u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      m.u64(t);
      m.u64(off);
    }
    endRecord(m, mat);
    ci.index_offsets[channel] = position_;
    write(m.data);
  }
  ci.index_length = position_ - index_start;
  chunk_indexes_.push_back(std::move(ci));
  chunk_.data.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

void McapWriter::addMetadata(std::string name, std::map<std::string, std::string> entries) {
  metadata_.push_back({std::move(name), std::move(entries)});
}

std::uint64_t McapWriter::messageCount(std::uint16_t channel) const {
  return channels_.at(channel - 1).count;
}

std::optional<std::string> McapWriter::close() {
  if (!file_) return error_.empty() ? std::optional<std::string>("not open") : error_;
  finishChunk();

  struct MetaIndex {
    std::uint64_t offset, length;
    std::string name;
  };
  std::vector<MetaIndex> meta_index;
  for (const auto& m : metadata_) {
    ByteBuffer b;
    const std::size_t at = beginRecord(b, kMetadata);
    str(b, m.name);
    stringMap(b, m.entries);
    endRecord(b, at);
    meta_index.push_back({position_, b.size(), m.name});
    write(b.data);
  }

  ByteBuffer end;
  const std::size_t eat = beginRecord(end, kDataEnd);
  end.u32(crc32Final(data_crc_));
  endRecord(end, eat);
  in_data_section_ = false;
  write(end.data);

  // Summary: records grouped by opcode, each group located by a Summary Offset.
  const std::uint64_t summary_start = position_;
  ByteBuffer s;
  struct Group {
    std::uint8_t op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t op, auto&& body) {
    const std::size_t before = s.size();
    body();
    if (s.size() > before) groups.push_back({op, summary_start + before, s.size() - before});
  };
  group(kSchema, [&] {
    for (const auto& sc : schemas_) schemaRecord(s, sc);
  });
  group(kChannel, [&] {
    for (const auto& c : channels_) channelRecord(s, c);
  });
  group(kChunkIndex, [&] {
    for (const auto& ci : chunk_indexes_) {
      const std::size_t at = beginRecord(s, kChunkIndex);
      s.u64(ci.start_time);
      s.u64(ci.end_time);
      s.u64(ci.offset);
      s.u64(ci.length);
      const std::size_t map_at = s.size();
      s.u32(0);
      for (const auto& [channel, off] : ci.index_offsets) {
        s.u16(channel);
        s.u64(off);
      }
      s.patchU32(map_at, static_cast<std::uint32_t>(s.size() - map_at - 4));
      s.u64(ci.index_length);
      str(s, "zstd");
      s.u64(ci.compressed_size);
      s.u64(ci.uncompressed_size);
      endRecord(s, at);
    }
  });
  group(kMetadataIndex, [&] {
    for (const auto& mi : meta_index) {
      const std::size_t at = beginRecord(s, kMetadataIndex);
      s.u64(mi.offset);
      s.u64(mi.length);
      str(s, mi.name);
      endRecord(s, at);
    }
  });
  group(kStatistics, [&] {
    const std::size_t at = beginRecord(s, kStatistics);
    s.u64(message_count_);
    s.u16(static_cast<std::uint16_t>(schemas_.size()));
    s.u32(static_cast<std::uint32_t>(channels_.size()));
    s.u32(0);  // attachments
    s.u32(static_cast<std::uint32_t>(metadata_.size()));
    s.u32(static_cast<std::uint32_t>(chunk_indexes_.size()));
    s.u64(message_count_ ? start_time_ : 0);
    s.u64(message_count_ ? end_time_ : 0);
    const std::size_t map_at = s.size();
    s.u32(0);
    for (const auto& c : channels_) {
      s.u16(c.id);
      s.u64(c.count);
    }
    s.patchU32(map_at, static_cast<std::uint32_t>(s.size() - map_at - 4));
    endRecord(s, at);
  });
  const std::uint64_t summary_offset_start = summary_start + s.size();
  for (const auto& g : groups) {
    const std::size_t at = beginRecord(s, kSummaryOffset);
    s.u8(g.op);
    s.u64(g.start);
    s.u64(g.length);
    endRecord(s, at);
  }
  // Footer; its CRC covers the summary, the summary offsets and the footer up to the CRC.
  s.u8(kFooter);
  s.u64(8 + 8 + 4);
  s.u64(summary_start);
  s.u64(summary_offset_start);
  s.u32(crc32(s.data));
  write(s.data);
  write(kMagic);
  if (std::fclose(file_) != 0 && error_.empty())
    error_ = std::string("close failed: ") + std::strerror(errno);
  file_ = nullptr;
  if (!error_.empty()) return error_;
  return std::nullopt;
}

void McapWriter::abandon() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

}  // namespace pingpose::session

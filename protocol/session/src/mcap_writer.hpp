#pragma once
// A writer of the MCAP format (spec: mcap.dev/spec, major version 0), internal to the
// exporter: zstd chunks, one Message Index per channel after each chunk, a summary with
// Schema, Channel, Chunk Index, Metadata Index and Statistics groups, Summary Offsets, and
// the CRCs the spec defines (chunk, data section, summary).
#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pingpose/protocol/bytes.hpp"

namespace pingpose::session {

using protocol::ByteBuffer;

class McapWriter {
 public:
  McapWriter(std::size_t chunk_bytes, int zstd_level);
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Writes the magic and Header record. Empty on success, else the error.
  std::optional<std::string> open(const std::string& path, const std::string& library);
  std::uint16_t addSchema(std::string name, std::string encoding, std::string data);
  std::uint16_t addChannel(std::uint16_t schema_id, std::string topic, std::string encoding);
  // Messages in non-decreasing log_time give the best index; any order is valid.
  void addMessage(std::uint16_t channel, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                  std::span<const std::uint8_t> data);
  void addMetadata(std::string name, std::map<std::string, std::string> entries);
  // Last chunk, Data End, summary, summary offsets, footer, magic; closes the file.
  std::optional<std::string> close();
  void abandon();  // closes without finishing (the caller removes the file)

  std::uint64_t messageCount(std::uint16_t channel) const;
  std::uint64_t bytesWritten() const { return position_; }

 private:
  struct Schema {
    std::uint16_t id;
    std::string name, encoding, data;
  };
  struct Channel {
    std::uint16_t id, schema_id;
    std::string topic, encoding;
    std::uint64_t count = 0;
    std::uint32_t sequence = 0;
    bool written = false;
  };
  struct ChunkIndex {
    std::uint64_t start_time, end_time, offset, length;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length, compressed_size, uncompressed_size;
  };
  void write(std::span<const std::uint8_t> bytes);
  void finishChunk();
  static void schemaRecord(ByteBuffer& b, const Schema& s);
  static void channelRecord(ByteBuffer& b, const Channel& c);

  std::size_t chunk_bytes_;
  int zstd_level_;
  std::FILE* file_ = nullptr;
  std::uint64_t position_ = 0;
  std::uint32_t data_crc_;
  bool in_data_section_ = true;
  std::string error_;
  void* cctx_ = nullptr;

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<bool> schema_written_;
  ByteBuffer chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::vector<std::uint8_t> compressed_;
  std::vector<ChunkIndex> chunk_indexes_;
  struct MetadataRec {
    std::string name;
    std::map<std::string, std::string> entries;
  };
  std::vector<MetadataRec> metadata_;
  std::uint64_t message_count_ = 0, start_time_ = 0, end_time_ = 0;
};

}  // namespace pingpose::session

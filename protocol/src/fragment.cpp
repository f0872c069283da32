#include "pingpose/protocol/fragment.hpp"

#include <algorithm>
#include <cstring>

#include "pingpose/protocol/codec.hpp"

namespace pingpose::protocol {

std::vector<Fragment> splitBlob(ContentType content, std::uint16_t transfer_id,
                                std::span<const std::uint8_t> blob, std::size_t max_data) {
  if (max_data == 0 || max_data > kMaxFragmentData) max_data = kMaxFragmentData;
  std::vector<Fragment> out;
  if (blob.size() > kMaxBlobBytes) return out;
  const std::size_t count = std::max<std::size_t>(1, (blob.size() + max_data - 1) / max_data);
  if (count > kMaxFragments) return out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    Fragment f;
    f.content = content;
    f.transfer_id = transfer_id;
    f.index = static_cast<std::uint16_t>(i);
    f.count = static_cast<std::uint16_t>(count);
    f.offset = static_cast<std::uint32_t>(i * max_data);
    f.total_size = static_cast<std::uint32_t>(blob.size());
    const std::size_t n = std::min(max_data, blob.size() - i * max_data);
    f.data.assign(blob.begin() + static_cast<std::ptrdiff_t>(i * max_data),
                  blob.begin() + static_cast<std::ptrdiff_t>(i * max_data + n));
    out.push_back(std::move(f));
  }
  return out;
}

namespace {
void putLe(std::vector<std::uint8_t>& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint64_t getLe(std::span<const std::uint8_t> in, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(in[at + i]) << (8 * i);
  return v;
}
}  // namespace

std::vector<std::uint8_t> encodeThumbnailBlob(const Thumbnail& t) {
  std::vector<std::uint8_t> out;
  out.reserve(10 + t.jpeg.size());
  putLe(out, t.time_us & 0xFFFFFFFFFFFFull, 6);
  putLe(out, t.width_px, 2);
  putLe(out, t.height_px, 2);
  out.insert(out.end(), t.jpeg.begin(), t.jpeg.end());
  return out;
}

std::optional<Thumbnail> decodeThumbnailBlob(std::span<const std::uint8_t> blob) {
  if (blob.size() < 10) return std::nullopt;
  Thumbnail t;
  t.time_us = getLe(blob, 0, 6);
  t.width_px = static_cast<std::uint16_t>(getLe(blob, 6, 2));
  t.height_px = static_cast<std::uint16_t>(getLe(blob, 8, 2));
  t.jpeg.assign(blob.begin() + 10, blob.end());
  return t;
}

std::vector<std::uint8_t> encodeConfigBlob(const ConfigText& c) {
  std::vector<std::uint8_t> out;
  out.reserve(4 + c.yaml.size());
  putLe(out, c.command_id, 4);
  out.insert(out.end(), c.yaml.begin(), c.yaml.end());
  return out;
}

std::optional<ConfigText> decodeConfigBlob(std::span<const std::uint8_t> blob) {
  if (blob.size() < 4) return std::nullopt;
  ConfigText c;
  c.command_id = static_cast<std::uint32_t>(getLe(blob, 0, 4));
  c.yaml.assign(reinterpret_cast<const char*>(blob.data()) + 4, blob.size() - 4);
  return c;
}

std::optional<std::vector<std::uint8_t>> Reassembler::add(std::uint16_t sender_id,
                                                          const Fragment& f,
                                                          Clock::time_point now) {
  // Fragments on their own terms (decodeUnsigned checks these too; add() may be called
  // directly).
  if (f.count == 0 || f.count > kMaxFragments || f.index >= f.count ||
      f.total_size > kMaxBlobBytes ||
      static_cast<std::uint64_t>(f.offset) + f.data.size() > f.total_size) {
    ++stats_.rejected_fragments;
    return std::nullopt;
  }
  const auto key = std::make_pair(sender_id, static_cast<std::uint8_t>(f.content));
  auto it = transfers_.find(key);
  auto newest = newest_id_.find(key);
  if (newest != newest_id_.end()) {
    // Transfer ids increase (mod 2^16): a fragment of an older transfer, or of a newer one's
    // already completed predecessor, must not start a transfer of its own.
    const auto ahead = static_cast<std::uint16_t>(f.transfer_id - newest->second);
    if (ahead == 0 && it == transfers_.end()) return std::nullopt;  // already completed
    if (ahead >= 0x8000) {
      ++stats_.rejected_fragments;
      return std::nullopt;
    }
  }
  if (it != transfers_.end() && it->second.transfer_id != f.transfer_id) {
    ++stats_.dropped_incomplete;  // a newer transfer replaces an incomplete older one
    transfers_.erase(it);
    it = transfers_.end();
  }
  newest_id_[key] = f.transfer_id;
  if (it == transfers_.end()) {
    Transfer t;
    t.transfer_id = f.transfer_id;
    t.count = f.count;
    t.total_size = f.total_size;
    t.have.assign(f.count, false);
    t.data.assign(f.total_size, 0);
    t.started = now;
    it = transfers_.emplace(key, std::move(t)).first;
  }
  Transfer& t = it->second;
  if (f.count != t.count || f.total_size != t.total_size) {
    ++stats_.rejected_fragments;
    return std::nullopt;
  }
  if (t.have[f.index]) return std::nullopt;  // duplicate
  if (!f.data.empty()) std::memcpy(t.data.data() + f.offset, f.data.data(), f.data.size());
  t.have[f.index] = true;
  ++t.received;
  if (t.received < t.count) return std::nullopt;
  std::vector<std::uint8_t> blob = std::move(t.data);
  transfers_.erase(it);
  ++stats_.completed;
  return blob;
}

void Reassembler::expire(Clock::time_point now) {
  for (auto it = transfers_.begin(); it != transfers_.end();) {
    if (now - it->second.started > timeout_) {
      ++stats_.dropped_incomplete;
      it = transfers_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace pingpose::protocol

// CSV export: one file per stream, units in the header names, shortest round-trip numbers.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include "pingpose/session/export.hpp"
#include "pingpose/session/export_fields.hpp"
#include "text_out.hpp"

namespace pingpose::session {

namespace pp = pingpose::protocol;
using pp::Field;
namespace fs = std::filesystem;

namespace {

class CsvFile {
 public:
  CsvFile(const fs::path& path, const std::string& header) : path_(path) {
    file_ = std::fopen(path.c_str(), "wb");
    buf_ = header + "\n";
  }
  ~CsvFile() {
    if (file_) std::fclose(file_);
  }
  bool ok() const { return file_ != nullptr && !failed_; }
  std::string& row() { return buf_; }
  // Ends the row; writes out in large blocks.
  void end() {
    buf_ += '\n';
    ++rows_;
    if (buf_.size() > (1 << 20)) flush();
  }
  void flush() {
    if (file_ && std::fwrite(buf_.data(), 1, buf_.size(), file_) != buf_.size()) failed_ = true;
    bytes_ += buf_.size();
    buf_.clear();
  }
  bool close() {
    flush();
    if (file_ && std::fclose(file_) != 0) failed_ = true;
    file_ = nullptr;
    return !failed_;
  }
  std::uint64_t rows() const { return rows_; }
  std::uint64_t bytes() const { return bytes_; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  std::FILE* file_ = nullptr;
  std::string buf_;
  std::uint64_t rows_ = 0, bytes_ = 0;
  bool failed_ = false;
};

void num(std::string& s, double v) {
  s += ',';
  if (std::isfinite(v)) appendShortest(s, v);
}
void unum(std::string& s, std::uint64_t v) {
  s += ',';
  appendUint(s, v);
}
void text(std::string& s, std::string_view v) {
  s += ',';
  appendCsvText(s, v);
}
void time(std::string& s, std::uint64_t t_us) {
  appendShortest(s, static_cast<double>(t_us) * 1e-6);
}

// The CSV columns of a field list: names from the enclosing prefixes, Field::csv (or key)
// and the unit; with a row, the values in the same order. A blank visitor writes empty cells
// (an absent optional).
class CsvFields {
 public:
  CsvFields(std::string* header, std::string* row) : header_(header), row_(row) {}
  void time(const Field& f, std::uint64_t t) {
    if (header_) column(f, leafName(f));
    if (cell()) appendShortest(*row_, static_cast<double>(t) * 1e-6);
  }
  template <class E>
  void enumeration(const Field& f, E e, int) {
    if (header_) column(f, leafName(f));
    if (cell()) appendCsvText(*row_, pp::toString(e));
  }
  void flag(const Field& f, bool b) {
    if (header_) column(f, leafName(f));
    if (cell()) appendUint(*row_, b ? 1 : 0);
  }
  void number(const Field& f, double v) {
    if (header_) column(f, leafName(f));
    if (cell() && std::isfinite(v)) appendShortest(*row_, v);
  }
  template <class T>
  void integer(const Field& f, T v) {
    if (f.export_scale != 0) return number(f, static_cast<double>(v) * f.export_scale);
    if (header_) column(f, leafName(f));
    if (cell()) appendUint(*row_, v);
  }
  void text(const Field& f, const std::string& v) {
    if (header_) column(f, leafName(f));
    if (cell()) appendCsvText(*row_, v);
  }
  void padding(std::size_t) {}
  template <class T>
  void count(const Field&, const std::vector<T>&) {}
  template <class Fn>
  void counters(const Field& f, const std::vector<std::uint32_t>& a, std::size_t n, Fn&& name) {
    for (std::size_t i = 0; i < n; ++i) {
      if (header_) column(f, stem(f) + "_" + name(i));
      if (cell()) appendUint(*row_, i < a.size() ? a[i] : 0);
    }
  }
  template <std::size_t N>
  void vector(const Field& f, const std::array<double, N>& a, const pp::Names<N>& names) {
    for (std::size_t i = 0; i < N; ++i) {
      if (header_) column(f, stem(f) + names[i] + unitSuffix(f));
      if (cell() && std::isfinite(a[i])) appendShortest(*row_, a[i]);
    }
  }
  template <std::size_t R, std::size_t C>
  void matrix(const Field& f, const std::array<std::array<double, C>, R>& m,
              const pp::Names<R>& rows, const pp::Names<C>& cols) {
    for (std::size_t r = 0; r < R; ++r)
      for (std::size_t c = 0; c < C; ++c) {
        if (header_) column(f, stem(f) + rows[r] + "_" + cols[c] + unitSuffix(f));
        if (cell() && std::isfinite(m[r][c])) appendShortest(*row_, m[r][c]);
      }
  }
  template <class Fn>
  void group(const Field& f, Fn&& fn) {
    if (!header_) return fn(*this);  // prefixes and units only name columns
    Scope s(*this, prefixOf(f), *f.unit ? f.unit : unit_);
    fn(*this);
  }
  template <class T>
  void object(const Field& f, const T& member) {
    group(f, [&](CsvFields& v) { pp::visitFields(v, member); });
  }
  template <class T, std::size_t N, class Fn>
  void indexed(const Field& f, const std::array<T, N>& a, const pp::Names<N>& names,
               const pp::Names<N>& units, Fn&& fn) {
    for (std::size_t i = 0; i < N; ++i) {
      if (!header_) {
        fn(*this, a[i]);
        continue;
      }
      Scope s(*this, prefixOf(f) + names[i] + "_", units[i]);
      fn(*this, a[i]);
    }
  }
  template <class T, class Fn>
  void optional(const Field& f, const std::optional<T>& o, Fn&& fn) {
    std::optional<Scope> s;
    if (header_) {
      s.emplace(*this, prefixOf(f), *f.unit ? f.unit : unit_);
      column(f, prefix_ + "valid", /*root=*/true);
    }
    if (cell()) appendUint(*row_, o ? 1 : 0);
    const bool blank = blank_;
    blank_ = blank_ || !o;
    const T absent{};
    fn(*this, o ? *o : absent);
    blank_ = blank;
  }

 private:
  struct Scope {
    Scope(CsvFields& v, std::string prefix, const char* unit)
        : v_(v), prefix_(v.prefix_), unit_(v.unit_) {
      v.prefix_ = std::move(prefix);
      v.unit_ = unit;
    }
    ~Scope() {
      v_.prefix_ = prefix_;
      v_.unit_ = unit_;
    }
    CsvFields& v_;
    std::string prefix_;
    const char* unit_;
  };
  const char* unitOf(const Field& f) const { return *f.unit ? f.unit : unit_; }
  std::string unitSuffix(const Field& f) const {
    const char* u = unitOf(f);
    return *u ? std::string("_") + u : std::string();
  }
  std::string leafName(const Field& f) const {
    return (f.csv ? std::string(f.csv) : std::string(f.key)) + unitSuffix(f);
  }
  std::string stem(const Field& f) const { return f.csv ? f.csv : f.key; }
  std::string prefixOf(const Field& f) const {
    return prefix_ + (f.csv ? std::string(f.csv) : std::string(f.key) + "_");
  }
  // name is after the prefix unless root (or the field is csv_root). Header only.
  void column(const Field& f, const std::string& name, bool root = false) {
    *header_ += ',';
    if (!root && !f.csv_root) *header_ += prefix_;
    *header_ += name;
  }
  // Starts a cell; true if a value goes in it.
  bool cell() {
    if (!row_) return false;
    *row_ += ',';
    return !blank_;
  }
  std::string* header_;
  std::string* row_;
  std::string prefix_;
  const char* unit_ = "";
  bool blank_ = false;
};

}  // namespace

template <class M>
std::string csvHeader() {
  std::string h = "t_s";
  CsvFields v(&h, nullptr);
  const M names_only{};
  pp::visitFields(v, names_only);
  return h;
}

template <class M>
void appendCsvRow(std::string& r, std::uint64_t t_us, const M& m) {
  time(r, t_us);
  CsvFields v(nullptr, &r);
  pp::visitFields(v, m);
}

#define PINGPOSE_CSV(M)                \
  template std::string csvHeader<M>(); \
  template void appendCsvRow<M>(std::string&, std::uint64_t, const M&);
PINGPOSE_CSV(pp::StateMessage)
PINGPOSE_CSV(pp::Heartbeat)
PINGPOSE_CSV(pp::Event)
PINGPOSE_CSV(pp::LinkStats)
PINGPOSE_CSV(pp::Ack)
PINGPOSE_CSV(pp::AutopilotStatus)
#undef PINGPOSE_CSV

std::optional<std::string> refuseExisting(const std::string& path, bool overwrite) {
  std::error_code ec;
  const fs::path p(path);
  if (overwrite || !fs::exists(p, ec)) return std::nullopt;
  if (fs::is_directory(p, ec) && fs::is_empty(p, ec)) return std::nullopt;  // nothing to lose
  return path + " exists: not overwritten";
}

Result<ExportStats> exportCsv(const SessionReader& session, const std::string& dir,
                              const ExportControl& control) {
  using R = Result<ExportStats>;
  if (auto refused = refuseExisting(dir, control.overwrite)) return R::failure(*refused);
  std::error_code ec;
  const fs::path root(dir);
  fs::create_directories(root / "thumbnails", ec);
  if (ec)
    return R::failure("cannot create " + (root / "thumbnails").string() + ": " + ec.message());

  CsvFile state(root / "state.csv", csvHeader<pp::StateMessage>());
  CsvFile events(root / "events.csv", csvHeader<pp::Event>());
  CsvFile heartbeats(root / "heartbeats.csv", csvHeader<pp::Heartbeat>());
  CsvFile commands(root / "commands.csv",
                   "t_s,command_id,kind,height_m,x_m,y_m,z_m,yaw_rad,axis,kp,ki,kd,output_min,"
                   "output_max,integral_limit,rate_hz,width_px,height_px,hue_min_deg,"
                   "hue_max_deg,min_saturation,min_value,sim_action,speed_m_s,direction_rad,"
                   "duration_s");
  CsvFile acks(root / "acks.csv", csvHeader<pp::Ack>() + ",since_command_s");
  CsvFile thumbnails(root / "thumbnails.csv", "t_s,agent_t_s,width_px,height_px,size_bytes,file");
  CsvFile gains(root / "gains.csv",
                "t_s,command_id,axis,kp,ki,kd,limits_given,output_min,output_max,integral_limit");
  CsvFile notes(root / "notes.csv", "t_s,text");
  CsvFile link_stats(root / "link_stats.csv", csvHeader<pp::LinkStats>());
  CsvFile autopilot(root / "autopilot.csv", csvHeader<pp::AutopilotStatus>());
  CsvFile* files[] = {&state,      &events, &heartbeats, &commands,   &acks,
                      &thumbnails, &gains,  &notes,      &link_stats, &autopilot};
  for (auto* f : files)
    if (!f->ok()) return R::failure("cannot create " + f->path().string());

  auto removeAll = [&] {
    for (auto* f : files) {
      f->close();
      fs::remove(f->path(), ec);
    }
    fs::remove_all(root / "thumbnails", ec);
  };

  std::map<std::uint32_t, std::uint64_t> command_time_us;  // first send of each id
  std::uint64_t thumbnail_no = 0, jpeg_bytes = 0;
  const std::size_t n = session.itemCount();
  for (std::size_t i = 0; i < n; ++i) {
    if ((i & 1023) == 0) {
      if (control.cancel && control.cancel->load()) {
        removeAll();
        return R::failure("export cancelled");
      }
      if (control.on_progress) control.on_progress(static_cast<double>(i) / static_cast<double>(n));
    }
    auto item = session.item(i);
    if (!item) continue;
    const std::uint64_t t = item->time_us;
    switch (item->kind) {
      case ItemKind::kState:
        appendCsvRow(state.row(), t, std::get<pp::StateMessage>(item->value));
        state.end();
        break;
      case ItemKind::kEvent:
        appendCsvRow(events.row(), t, std::get<pp::Event>(item->value));
        events.end();
        break;
      case ItemKind::kHeartbeat:
        appendCsvRow(heartbeats.row(), t, std::get<pp::Heartbeat>(item->value));
        heartbeats.end();
        break;
      case ItemKind::kCommand: {
        const auto& c = std::get<pp::Command>(item->value);
        command_time_us.emplace(c.id, t);
        auto& r = commands.row();
        time(r, t);
        unum(r, c.id);
        text(r, pp::toString(c.kind()));
        std::string cells[23];  // height .. duration_s, empty unless the kind has it
        auto put = [](std::string& cell, double v) { appendShortest(cell, asTypedFloat(v)); };
        std::visit(
            [&](const auto& b) {
              using T = std::decay_t<decltype(b)>;
              if constexpr (std::is_same_v<T, pp::TakeOffCmd>) {
                put(cells[0], b.height_m);
              } else if constexpr (std::is_same_v<T, pp::SetSetpointCmd>) {
                put(cells[1], b.x_m);
                put(cells[2], b.y_m);
                put(cells[3], b.z_m);
                put(cells[4], b.yaw_rad);
              } else if constexpr (std::is_same_v<T, pp::SetGainsCmd>) {
                cells[5] = pp::toString(b.axis);
                put(cells[6], b.kp);
                put(cells[7], b.ki);
                put(cells[8], b.kd);
                if (b.limits_given) {
                  put(cells[9], b.output_min);
                  put(cells[10], b.output_max);
                  put(cells[11], b.integral_limit);
                }
              } else if constexpr (std::is_same_v<T, pp::SetThumbnailsCmd>) {
                put(cells[12], b.rate_hz);
                put(cells[13], b.width_px);
                put(cells[14], b.height_px);
              } else if constexpr (std::is_same_v<T, pp::SetColourThresholdsCmd>) {
                put(cells[15], b.hue_min_deg);
                put(cells[16], b.hue_max_deg);
                put(cells[17], b.min_saturation);
                put(cells[18], b.min_value);
              } else if constexpr (std::is_same_v<T, pp::SimulatorCmd>) {
                cells[19] = pp::toString(b.action);
                if (b.action == pp::SimAction::kPlace) {
                  put(cells[1], b.x_m);
                  put(cells[2], b.y_m);
                  put(cells[4], b.yaw_rad);
                } else if (b.action == pp::SimAction::kGust) {
                  put(cells[20], b.speed_m_s);
                  put(cells[21], b.direction_rad);
                  put(cells[22], b.duration_s);
                }
              }
            },
            c.body);
        for (const auto& cell : cells) {
          r += ',';
          r += cell;
        }
        commands.end();
        break;
      }
      case ItemKind::kAck:
      case ItemKind::kCommandTimeout: {
        auto& r = acks.row();
        std::uint32_t id;
        if (item->kind == ItemKind::kAck) {
          const auto& a = std::get<pp::Ack>(item->value);
          id = a.command_id;
          appendCsvRow(r, t, a);
        } else {
          // A timeout row in the Ack columns.
          time(r, t);
          id = std::get<CommandTimeout>(item->value).command_id;
          unum(r, id);
          text(r, "");
          text(r, "timeout");
          text(r, "no acknowledgement");
        }
        auto sent = command_time_us.find(id);
        r += ',';
        if (sent != command_time_us.end() && t >= sent->second)
          appendShortest(r, static_cast<double>(t - sent->second) * 1e-6);
        acks.end();
        break;
      }
      case ItemKind::kThumbnail: {
        const auto& th = std::get<pp::Thumbnail>(item->value);
        char name[32];
        std::snprintf(name, sizeof name, "%06llu.jpg",
                      static_cast<unsigned long long>(thumbnail_no++));
        std::FILE* f = std::fopen((root / "thumbnails" / name).c_str(), "wb");
        if (!f || std::fwrite(th.jpeg.data(), 1, th.jpeg.size(), f) != th.jpeg.size()) {
          if (f) std::fclose(f);
          removeAll();
          return R::failure("cannot write " + (root / "thumbnails" / name).string());
        }
        std::fclose(f);
        jpeg_bytes += th.jpeg.size();
        auto& r = thumbnails.row();
        time(r, t);
        num(r, static_cast<double>(th.time_us) * 1e-6);
        unum(r, th.width_px);
        unum(r, th.height_px);
        unum(r, th.jpeg.size());
        text(r, std::string("thumbnails/") + name);
        thumbnails.end();
        break;
      }
      case ItemKind::kGainChange: {
        const auto& g = std::get<GainChange>(item->value);
        auto& r = gains.row();
        time(r, t);
        unum(r, g.command_id);
        text(r, pp::toString(g.gains.axis));
        num(r, g.gains.kp);
        num(r, g.gains.ki);
        num(r, g.gains.kd);
        unum(r, g.gains.limits_given);
        num(r, g.gains.output_min);
        num(r, g.gains.output_max);
        num(r, g.gains.integral_limit);
        gains.end();
        break;
      }
      case ItemKind::kNote: {
        auto& r = notes.row();
        time(r, t);
        text(r, std::get<Note>(item->value).text);
        notes.end();
        break;
      }
      case ItemKind::kLinkStats:
        appendCsvRow(link_stats.row(), t, std::get<pp::LinkStats>(item->value));
        link_stats.end();
        break;
      case ItemKind::kAutopilot:
        appendCsvRow(autopilot.row(), t, std::get<pp::AutopilotStatus>(item->value));
        autopilot.end();
        break;
      case ItemKind::kConfig:
      case ItemKind::kMetadata:
        break;
    }
  }
  ExportStats stats;
  for (auto* f : files) {
    if (!f->close()) {
      removeAll();
      return R::failure("cannot write " + f->path().string());
    }
    stats.counts[f->path().filename().string()] = f->rows();
    stats.bytes += f->bytes();
  }
  stats.bytes += jpeg_bytes;
  Metadata meta = session.metadata();
  if (auto c = session.latestOf(ItemKind::kConfig, UINT64_MAX))
    if (auto it = session.item(*c)) meta["config"] = std::get<pp::ConfigText>(it->value).yaml;
  std::ofstream(root / "metadata.yaml") << metadataToYaml(meta);
  if (control.on_progress) control.on_progress(1.0);
  return stats;
}

}  // namespace pingpose::session

// CSV export: one file per stream, units in the header names, shortest round-trip numbers.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "json_out.hpp"
#include "pingpose/session/export.hpp"

namespace pingpose::session {

namespace pp = pingpose::protocol;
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
  if (std::isfinite(v)) appendNumber(s, v);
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
  appendNumber(s, static_cast<double>(t_us) * 1e-6);
}

std::string stateHeader() {
  std::string h =
      "t_s,agent_t_s,flight_state,pose_valid,markers_valid,confidence,x_m,y_m,z_m,roll_rad,"
      "pitch_rad,yaw_rad,vx_m_s,vy_m_s,vz_m_s";
  for (const char* m : {"L", "M", "R", "S"})
    h += std::string(",marker_") + m + "_u_px,marker_" + m + "_v_px";
  h += ",setpoint_x_m,setpoint_y_m,setpoint_z_m,setpoint_yaw_rad";
  const char* units[] = {"rad", "rad", "rad_s", "n"};
  for (int a = 0; a < pp::kAxisCount; ++a) {
    const std::string p = std::string(",pid_") + pp::toString(static_cast<pp::Axis>(a)) + "_";
    for (const char* term : {"p", "i", "d", "out"}) h += p + term + "_" + units[a];
  }
  h += ",cmd_roll_rad,cmd_pitch_rad,cmd_yaw_rate_rad_s,cmd_thrust_n,motors_on,detect_us,pose_us,"
       "control_us,total_us,truth_valid,truth_x_m,truth_y_m,truth_z_m,truth_roll_rad,"
       "truth_pitch_rad,truth_yaw_rad";
  return h;
}

void stateRow(std::string& r, std::uint64_t t_us, const pp::StateMessage& s) {
  time(r, t_us);
  num(r, static_cast<double>(s.time_us) * 1e-6);
  text(r, pp::toString(s.flight_state));
  unum(r, s.pose_valid);
  unum(r, s.markers_valid);
  num(r, s.confidence);
  for (double v : s.position_m) num(r, v);
  for (double v : s.rpy_rad) num(r, v);
  for (double v : s.velocity_m_s) num(r, v);
  for (const auto& m : s.markers_px) {
    num(r, m[0]);
    num(r, m[1]);
  }
  for (double v : s.setpoint_position_m) num(r, v);
  num(r, s.setpoint_yaw_rad);
  for (const auto& p : s.pid) {
    num(r, p.p);
    num(r, p.i);
    num(r, p.d);
    num(r, p.output);
  }
  num(r, s.command.roll_rad);
  num(r, s.command.pitch_rad);
  num(r, s.command.yaw_rate_rad_s);
  num(r, s.command.thrust_n);
  unum(r, s.command.motors_on);
  num(r, s.timing.detect_us);
  num(r, s.timing.pose_us);
  num(r, s.timing.control_us);
  num(r, s.timing.total_us);
  unum(r, s.truth.has_value());
  if (s.truth) {
    for (double v : s.truth->position_m) num(r, v);
    for (double v : s.truth->rpy_rad) num(r, v);
  } else {
    r += ",,,,,,";
  }
}

}  // namespace

Result<ExportStats> exportCsv(const SessionReader& session, const std::string& dir,
                              const ExportControl& control) {
  using R = Result<ExportStats>;
  std::error_code ec;
  const fs::path root(dir);
  fs::create_directories(root / "thumbnails", ec);
  if (ec)
    return R::failure("cannot create " + (root / "thumbnails").string() + ": " + ec.message());

  CsvFile state(root / "state.csv", stateHeader());
  CsvFile events(root / "events.csv", "t_s,agent_t_s,severity,text");
  CsvFile heartbeats(root / "heartbeats.csv", "t_s,flight_state,simulating,uptime_s");
  CsvFile commands(root / "commands.csv",
                   "t_s,command_id,kind,height_m,x_m,y_m,z_m,yaw_rad,axis,kp,ki,kd,output_min,"
                   "output_max,integral_limit,rate_hz,width_px,height_px,hue_min_deg,"
                   "hue_max_deg,min_saturation,min_value");
  CsvFile acks(root / "acks.csv", "t_s,command_id,kind,status,reason,since_command_s");
  CsvFile thumbnails(root / "thumbnails.csv", "t_s,agent_t_s,width_px,height_px,size_bytes,file");
  CsvFile gains(root / "gains.csv",
                "t_s,command_id,axis,kp,ki,kd,limits_given,output_min,output_max,integral_limit");
  CsvFile notes(root / "notes.csv", "t_s,text");
  std::string link_header = "t_s,agent_t_s,ground_stations,received,accepted,duplicate_commands";
  for (int k = 1; k < pp::kDropReasonCount; ++k)
    link_header += std::string(",dropped_") + pp::toString(static_cast<pp::DropReason>(k));
  CsvFile link_stats(root / "link_stats.csv", link_header);
  CsvFile* files[] = {&state,      &events, &heartbeats, &commands,  &acks,
                      &thumbnails, &gains,  &notes,      &link_stats};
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
        stateRow(state.row(), t, std::get<pp::StateMessage>(item->value));
        state.end();
        break;
      case ItemKind::kEvent: {
        const auto& e = std::get<pp::Event>(item->value);
        auto& r = events.row();
        time(r, t);
        num(r, static_cast<double>(e.time_us) * 1e-6);
        text(r, pp::toString(e.severity));
        text(r, e.text);
        events.end();
        break;
      }
      case ItemKind::kHeartbeat: {
        const auto& h = std::get<pp::Heartbeat>(item->value);
        auto& r = heartbeats.row();
        time(r, t);
        text(r, pp::toString(h.flight_state));
        unum(r, h.simulating);
        num(r, h.uptime_ms * 1e-3);
        heartbeats.end();
        break;
      }
      case ItemKind::kCommand: {
        const auto& c = std::get<pp::Command>(item->value);
        command_time_us.emplace(c.id, t);
        auto& r = commands.row();
        time(r, t);
        unum(r, c.id);
        text(r, pp::toString(c.kind()));
        std::string cells[19];  // height .. min_value, empty unless the kind has it
        auto put = [](std::string& cell, double v) { appendNumber(cell, v); };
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
        time(r, t);
        std::uint32_t id;
        if (item->kind == ItemKind::kAck) {
          const auto& a = std::get<pp::Ack>(item->value);
          id = a.command_id;
          unum(r, id);
          text(r, pp::toString(a.kind));
          text(r, pp::toString(a.status));
          text(r, a.reason);
        } else {
          id = std::get<CommandTimeout>(item->value).command_id;
          unum(r, id);
          text(r, "");
          text(r, "timeout");
          text(r, "no acknowledgement");
        }
        auto sent = command_time_us.find(id);
        r += ',';
        if (sent != command_time_us.end() && t >= sent->second)
          appendNumber(r, static_cast<double>(t - sent->second) * 1e-6);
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
      case ItemKind::kLinkStats: {
        const auto& l = std::get<pp::LinkStats>(item->value);
        auto& r = link_stats.row();
        time(r, t);
        num(r, static_cast<double>(l.time_us) * 1e-6);
        unum(r, l.ground_stations);
        unum(r, l.received);
        unum(r, l.accepted);
        unum(r, l.duplicate_commands);
        for (int k = 1; k < pp::kDropReasonCount; ++k)
          unum(r, static_cast<std::size_t>(k - 1) < l.dropped.size() ? l.dropped[k - 1] : 0);
        link_stats.end();
        break;
      }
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

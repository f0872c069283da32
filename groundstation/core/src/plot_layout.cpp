#include "pingpose/gs/plot_layout.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "pingpose/gs/plot_fields.hpp"

namespace pingpose::gs {

namespace {

constexpr const char* kFormat = "pingpose-plot-layout";
constexpr int kVersion = 1;

bool validIndex(const PlotLayout& l, PlotIndex i) {
  return i.row >= 0 && i.row < static_cast<int>(l.rows.size()) && i.column >= 0 &&
         i.column < static_cast<int>(l.rows[static_cast<std::size_t>(i.row)].size());
}

}  // namespace

const char* toString(PlotKind kind) {
  return kind == PlotKind::kXY ? "xy" : "time";
}

int PlotLayout::plotCount() const {
  int n = 0;
  for (const auto& r : rows) n += static_cast<int>(r.size());
  return n;
}

std::optional<PlotIndex> PlotLayout::indexOf(int n) const {
  if (n < 0) return std::nullopt;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (n < static_cast<int>(rows[r].size())) return PlotIndex{static_cast<int>(r), n};
    n -= static_cast<int>(rows[r].size());
  }
  return std::nullopt;
}

const PlotSpec* PlotLayout::at(PlotIndex i) const {
  return validIndex(*this, i)
             ? &rows[static_cast<std::size_t>(i.row)][static_cast<std::size_t>(i.column)]
             : nullptr;
}

PlotSpec* PlotLayout::at(PlotIndex i) {
  return validIndex(*this, i)
             ? &rows[static_cast<std::size_t>(i.row)][static_cast<std::size_t>(i.column)]
             : nullptr;
}

PlotLayout defaultPlotLayout() {
  PlotLayout l;
  l.window_s = 30;
  l.rows.push_back({{PlotKind::kTime, "", {"position.x", "setpoint.position.x"}},
                    {PlotKind::kTime, "", {"position.y", "setpoint.position.y"}}});
  l.rows.push_back(
      {{PlotKind::kTime, "", {"position.z", "setpoint.position.z"}},
       {PlotKind::kTime, "", {"derived.yaw_unwrapped", "derived.setpoint_yaw_unwrapped"}}});
  l.rows.push_back(
      {{PlotKind::kXY, "position.x", {"position.y"}}, {PlotKind::kTime, "", {"confidence"}}});
  return l;
}

PlotIndex appendPlot(PlotLayout& layout, PlotKind kind) {
  PlotSpec p;
  p.kind = kind;
  layout.rows.push_back({p});
  return {static_cast<int>(layout.rows.size()) - 1, 0};
}

std::optional<PlotIndex> splitPlot(PlotLayout& layout, PlotIndex i, SplitDirection direction) {
  const PlotSpec* source = layout.at(i);
  if (!source) return std::nullopt;
  PlotSpec p;
  p.kind = source->kind;
  if (direction == SplitDirection::kRight) {
    auto& row = layout.rows[static_cast<std::size_t>(i.row)];
    row.insert(row.begin() + i.column + 1, p);
    return PlotIndex{i.row, i.column + 1};
  }
  layout.rows.insert(layout.rows.begin() + i.row + 1, std::vector<PlotSpec>{p});
  return PlotIndex{i.row + 1, 0};
}

bool removePlot(PlotLayout& layout, PlotIndex i) {
  if (!layout.at(i)) return false;
  auto& row = layout.rows[static_cast<std::size_t>(i.row)];
  row.erase(row.begin() + i.column);
  if (row.empty()) layout.rows.erase(layout.rows.begin() + i.row);
  return true;
}

bool addField(PlotLayout& layout, PlotIndex i, const std::string& key) {
  PlotSpec* p = layout.at(i);
  if (!p || !findPlotField(key)) return false;
  if (p->kind == PlotKind::kXY && p->x.empty()) {
    p->x = key;
    return true;
  }
  if (std::find(p->fields.begin(), p->fields.end(), key) == p->fields.end())
    p->fields.push_back(key);
  return true;
}

bool removeField(PlotLayout& layout, PlotIndex i, const std::string& key) {
  PlotSpec* p = layout.at(i);
  if (!p) return false;
  const auto it = std::find(p->fields.begin(), p->fields.end(), key);
  if (it != p->fields.end()) {
    p->fields.erase(it);
    return true;
  }
  if (p->kind == PlotKind::kXY && p->x == key) {
    p->x.clear();
    return true;
  }
  return false;
}

std::string serializePlotLayout(const PlotLayout& layout) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kFormat;
  out << YAML::Key << "version" << YAML::Value << kVersion;
  out << YAML::Key << "window_s" << YAML::Value << layout.window_s;
  out << YAML::Key << "rows" << YAML::Value << YAML::BeginSeq;
  for (const auto& row : layout.rows) {
    out << YAML::BeginSeq;
    for (const PlotSpec& p : row) {
      out << YAML::BeginMap;
      out << YAML::Key << "kind" << YAML::Value << toString(p.kind);
      if (p.kind == PlotKind::kXY) out << YAML::Key << "x" << YAML::Value << p.x;
      out << YAML::Key << "fields" << YAML::Value << YAML::Flow << p.fields;
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Result<PlotLayout> parsePlotLayout(const std::string& yaml, const std::string& source) {
  using R = Result<PlotLayout>;
  auto fail = [&source](const std::string& what) { return R::failure(source + ": " + what); };
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    return fail(std::string("not YAML: ") + e.what());
  }
  if (!root.IsMap()) return fail("not a plot layout (a mapping with format, version, rows)");
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (k != "format" && k != "version" && k != "window_s" && k != "rows")
      return fail("unknown key '" + k + "'");
  }
  try {
    if (!root["format"] || root["format"].as<std::string>() != kFormat)
      return fail(std::string("format: must be '") + kFormat + "'");
    if (!root["version"] || root["version"].as<int>() != kVersion)
      return fail("version: must be " + std::to_string(kVersion));
    PlotLayout l;
    if (root["window_s"]) {
      l.window_s = root["window_s"].as<double>();
      if (!std::isfinite(l.window_s)) return fail("window_s: must be a number");
    }
    const YAML::Node rows = root["rows"];
    if (!rows || !rows.IsSequence()) return fail("rows: must be a list of rows");
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const std::string rname = "rows[" + std::to_string(r) + "]";
      if (!rows[r].IsSequence() || rows[r].size() == 0)
        return fail(rname + ": must be a non-empty list of plots");
      std::vector<PlotSpec> row;
      for (std::size_t c = 0; c < rows[r].size(); ++c) {
        const YAML::Node n = rows[r][c];
        const std::string pname = rname + "[" + std::to_string(c) + "]";
        if (!n.IsMap()) return fail(pname + ": must be a mapping with kind and fields");
        for (const auto& kv : n) {
          const std::string k = kv.first.as<std::string>();
          if (k != "kind" && k != "x" && k != "fields")
            return fail(pname + ": unknown key '" + k + "'");
        }
        PlotSpec p;
        const std::string kind = n["kind"] ? n["kind"].as<std::string>() : "";
        if (kind == "time")
          p.kind = PlotKind::kTime;
        else if (kind == "xy")
          p.kind = PlotKind::kXY;
        else
          return fail(pname + ".kind: '" + kind + "' is not time or xy");
        if (n["x"]) {
          if (p.kind != PlotKind::kXY) return fail(pname + ".x: only an xy plot has an x field");
          p.x = n["x"].as<std::string>();
          if (!p.x.empty() && !findPlotField(p.x))
            return fail(pname + ".x: unknown field '" + p.x + "'");
        }
        if (n["fields"]) {
          if (!n["fields"].IsSequence()) return fail(pname + ".fields: must be a list");
          for (std::size_t f = 0; f < n["fields"].size(); ++f) {
            const std::string key = n["fields"][f].as<std::string>();
            if (!findPlotField(key))
              return fail(pname + ".fields[" + std::to_string(f) + "]: unknown field '" + key +
                          "'");
            p.fields.push_back(key);
          }
        }
        row.push_back(std::move(p));
      }
      l.rows.push_back(std::move(row));
    }
    return l;
  } catch (const YAML::Exception& e) {
    return fail(std::string("bad value: ") + e.what());
  }
}

Result<PlotLayout> loadPlotLayout(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Result<PlotLayout>::failure(path + ": cannot be read");
  std::stringstream s;
  s << in.rdbuf();
  return parsePlotLayout(s.str(), path);
}

std::optional<std::string> savePlotLayout(const std::string& path, const PlotLayout& layout) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) return path + ": cannot be written";
  out << "# pingpose-gs plot layout (docs/groundstation.md, \"Plot workspace\")\n"
      << serializePlotLayout(layout);
  out.close();
  if (!out) return path + ": write failed";
  return std::nullopt;
}

}  // namespace pingpose::gs

#pragma once
// The plot workspace's layout (docs/groundstation.md, "Plot workspace"): rows of plots, each
// a time plot (fields against agent time) or an XY plot (fields against one x field), and
// the time window. Saved and loaded as YAML; every field is a key of plotFields().
#include <optional>
#include <string>
#include <vector>

#include "pingpose/common/result.hpp"

namespace pingpose::gs {

enum class PlotKind { kTime, kXY };
const char* toString(PlotKind kind);  // "time", "xy"

struct PlotSpec {
  PlotKind kind = PlotKind::kTime;
  std::string x;                    // kXY: the x field (empty until one is given)
  std::vector<std::string> fields;  // time: against time; kXY: against x
  bool operator==(const PlotSpec&) const = default;
};

// A plot's place: row, then column within the row.
struct PlotIndex {
  int row = 0, column = 0;
  bool operator==(const PlotIndex&) const = default;
};

enum class SplitDirection { kRight, kBelow };

struct PlotLayout {
  std::vector<std::vector<PlotSpec>> rows;  // no empty row
  double window_s = 30;                     // <= 0: the whole session
  bool operator==(const PlotLayout&) const = default;

  int plotCount() const;
  // Row-major position n (0-based) -> index; nullopt beyond plotCount().
  std::optional<PlotIndex> indexOf(int n) const;
  const PlotSpec* at(PlotIndex i) const;
  PlotSpec* at(PlotIndex i);
};

// Position, attitude (yaw unwrapped), the trajectory x-y and the confidence.
PlotLayout defaultPlotLayout();

// Edits; false (and no change) for an index that does not exist or a field that is not a
// plotFields() key.
// A new plot of kind in a new row at the bottom.
PlotIndex appendPlot(PlotLayout& layout, PlotKind kind);
// A new empty plot of the same kind to the right of i (same row) or below it (a new row).
std::optional<PlotIndex> splitPlot(PlotLayout& layout, PlotIndex i, SplitDirection direction);
// Removes plot i (and its row when it was the last of it).
bool removePlot(PlotLayout& layout, PlotIndex i);
// A field dropped on plot i: a time plot adds it (once); an XY plot without x takes it as x,
// else adds it against x.
bool addField(PlotLayout& layout, PlotIndex i, const std::string& key);
bool removeField(PlotLayout& layout, PlotIndex i, const std::string& key);

// YAML text; parse errors name source (the file), the key and the value.
std::string serializePlotLayout(const PlotLayout& layout);
Result<PlotLayout> parsePlotLayout(const std::string& yaml, const std::string& source);
Result<PlotLayout> loadPlotLayout(const std::string& path);
// Writes the file (replacing it); the error names the path.
std::optional<std::string> savePlotLayout(const std::string& path, const PlotLayout& layout);

}  // namespace pingpose::gs

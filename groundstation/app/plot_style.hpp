#pragma once
// What every plot of the ground station shares: small fonts, the legend beside the axis rect
// (never over the data, so never over the newest samples at the right edge), left margins
// that grow to fit the value axis' title and tick labels, fast thin traces.
#include <QString>

class QCustomPlot;

namespace pingpose::gs::ui {

// Left margin the plots of one column start from, so that their time axes line up; a plot
// whose tick labels need more gets more (auto margins never clip the title).
inline constexpr int kPlotLeftMargin = 72;

// The time windows the plot views offer; 0: the whole session.
struct PlotWindowChoice {
  const char* label;
  double seconds;
};
inline constexpr PlotWindowChoice kPlotWindows[] = {
    {"10 s", 10},   {"30 s", 30},    {"1 min", 60},    {"2 min", 120},
    {"5 min", 300}, {"10 min", 600}, {"30 min", 1800}, {"whole session", 0}};

// Where the legend goes: beside the axis rect (short names) or above it, wrapping into rows
// (long names with values).
enum class LegendPlace { kRight, kTop };
void stylePlot(QCustomPlot* plot, LegendPlace legend = LegendPlace::kRight);
// Why an axis title of the plot would be drawn clipped at its current size (empty: both
// titles fit): the value axis' title longer than the axis rect is high, or the left margin
// narrower than title plus tick labels. Call after a replot (tick labels are known then).
QString axisTitleClipping(const QCustomPlot* plot);
// True when the legend lies outside the axis rect (it covers no data).
bool legendOutsideData(const QCustomPlot* plot);

}  // namespace pingpose::gs::ui

#pragma once
// The live plots: position with setpoints (and simulator truth), attitude, confidence and
// each PID's terms, drawn from the telemetry store with min/max decimation. refresh() is
// called by the window's frame timer (<= 30 fps) and redraws only the visible tab.
#include <QWidget>
#include <vector>

#include "pingpose/gs/telemetry_store.hpp"

class QCustomPlot;
class QCPAbstractItem;
class QComboBox;
class QCheckBox;
class QPushButton;
class QScrollBar;
class QTabWidget;
class QLabel;

namespace pingpose::gs::ui {

class PlotsView : public QWidget {
  Q_OBJECT
 public:
  explicit PlotsView(QWidget* parent = nullptr);

  // Redraws the visible plots from store if it changed (or force). Returns true when a
  // replot was issued.
  bool refresh(const TelemetryStore& store, bool force = false);
  // Synchronous replot of the visible plots (benchmarks, screenshots).
  void replotNow();

  // Visible time window in seconds; <= 0 means the whole session.
  void setWindowSeconds(double seconds);
  double windowSeconds() const { return window_s_; }
  void setPaused(bool paused);
  bool paused() const { return paused_; }
  void setAutoscale(bool on);
  void showTab(int index);
  // Points drawn in graph g of plot p of the visible tab (tests).
  int pointCount(int plot, int graph) const;
  // Vertical marks on every plot's time axis at agent time t (seconds), labelled (gain
  // changes). Replaces the previous marks.
  void setMarkers(const std::vector<std::pair<double, QString>>& marks);
  int markerCount() const { return static_cast<int>(marks_.size()); }
  int visiblePlotCount() const;
  // Plot p of tab t (tests: titles, legends).
  QCustomPlot* plotAt(int tab, int plot) const {
    return pages_[static_cast<std::size_t>(tab)][static_cast<std::size_t>(plot)].plot;
  }
  int tabCount() const { return static_cast<int>(pages_.size()); }

 private:
  struct Trace {
    Series series;
    double scale;  // display unit per stored unit (rad -> deg)
  };
  struct Plot {
    QCustomPlot* plot = nullptr;
    std::vector<Trace> traces;  // graph i shows traces[i]
    std::vector<bool> truth;    // graph i is a truth trace (hidden without truth)
  };
  Plot makePlot(QWidget* parent, const QString& y_label,
                const std::vector<std::tuple<QString, Series, double, QColor, bool, bool>>& graphs);
  void onUserRange(QCustomPlot* source);
  void updateScrollBar(const TelemetryStore& store);

  std::vector<std::pair<double, QString>> marks_;
  std::vector<std::pair<QCustomPlot*, QCPAbstractItem*>> mark_items_;
  QTabWidget* tabs_ = nullptr;
  std::vector<std::vector<Plot>> pages_;
  QComboBox* window_combo_ = nullptr;
  QCheckBox* pause_box_ = nullptr;
  QPushButton* autoscale_button_ = nullptr;
  QScrollBar* scroll_ = nullptr;
  QLabel* range_label_ = nullptr;
  double window_s_ = 30;
  bool paused_ = false;
  bool autoscale_ = true;
  bool updating_ = false;
  double view_end_s_ = 0;  // right edge while paused
  std::uint64_t drawn_version_ = ~std::uint64_t{0};
  int drawn_tab_ = -1;
  bool dirty_ = true;
  std::vector<double> t_, v_;
};

}  // namespace pingpose::gs::ui

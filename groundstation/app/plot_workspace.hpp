#pragma once
// The plot workspace (docs/groundstation.md, "Plot workspace"), PlotJuggler's habit: a tree
// of every telemetry field (plotFields()) to drag onto plots; time and XY plots in rows that
// can be added, split and removed; a cursor synced across the plots with each trace's value
// at it; the agent's events and this station's commands marked on the time axes; a second
// run overlaid for comparison; layouts saved to and loaded from YAML files. The model is the
// Qt-free PlotLayout; this widget draws it from a GroundSession.
#include <QWidget>
#include <memory>
#include <optional>
#include <vector>

#include "pingpose/gs/log_catalog.hpp"
#include "pingpose/gs/plot_layout.hpp"
#include "pingpose/gs/session.hpp"

class QComboBox;
class QCustomPlot;
class QCPItemStraightLine;
class QLabel;
class QLineEdit;
class QMimeData;
class QPushButton;
class QSplitter;
class QTreeWidget;

namespace pingpose::gs::ui {

// The MIME type of a field dragged from the tree: its key as UTF-8.
inline constexpr const char* kFieldMimeType = "application/x-pingpose-plot-field";

class PlotWorkspace : public QWidget {
  Q_OBJECT
 public:
  explicit PlotWorkspace(QWidget* parent = nullptr);
  ~PlotWorkspace() override;

  void setPlotLayout(const PlotLayout& layout);
  const PlotLayout& plotLayout() const { return layout_; }
  // Redraws from the session when its data changed (or force); true when it redrew.
  bool refresh(const GroundSession& session, bool force = false);
  // Synchronous repaint of every plot (benchmarks, screenshots).
  void replotNow();

  // The visible time window, s (<= 0: the whole session); part of the layout.
  void setWindowSeconds(double seconds);
  double windowSeconds() const { return layout_.window_s; }

  // The cursor (agent time, s), shown on every plot; nullopt hides it.
  void setCursorTime(std::optional<double> t_s);
  std::optional<double> cursorTime() const { return cursor_s_; }

  // Another run drawn under this one, aligned at both runs' first take-off; nullptr: none.
  void setOverlay(std::shared_ptr<const OverlayRun> run);
  const OverlayRun* overlay() const { return overlay_.get(); }

  // Plot n (row-major) is the one the buttons act on.
  void selectPlot(int n);
  int selectedPlot() const { return selected_; }
  void addPlot(PlotKind kind);
  void splitSelected(SplitDirection direction);
  void removeSelected();
  // What a drop of a field on plot n does (and the tree's double-click on the selected one).
  bool dropField(int n, const QString& key);

  // Layout files; false with the reason (naming the file and key) in *error.
  bool saveLayout(const QString& path, QString* error);
  bool loadLayout(const QString& path, QString* error);

  // --- For tests and the benchmark ---
  int plotCount() const { return static_cast<int>(plots_.size()); }
  QCustomPlot* plot(int n) const;
  // The legend texts of plot n, with the values at the cursor.
  QStringList legendTexts(int n) const;
  // Event and command marks drawn on plot n.
  int markerCount(int n) const;
  QTreeWidget* fieldTree() const { return tree_; }
  // The drag data the tree makes for a field.
  static QMimeData* fieldMime(const QString& key);

 signals:
  void cursorMoved(double t_s);
  void layoutChanged();

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  struct Trace;
  struct PlotView;
  void rebuild();
  void buildTree();
  void drawTime(PlotView& v, const GroundSession& s, double t0, double t1);
  void drawXY(PlotView& v, const TelemetryStore& store, double t0, double t1);
  void updateButtons();
  int indexOfPlot(const QObject* plot) const;
  void changed();

  PlotLayout layout_;
  std::vector<std::unique_ptr<PlotView>> plots_;
  int selected_ = 0;
  std::optional<double> cursor_s_;
  std::shared_ptr<const OverlayRun> overlay_;
  std::uint64_t drawn_version_ = ~std::uint64_t{0};
  std::uint64_t drawn_events_ = ~std::uint64_t{0};
  bool dirty_ = true;
  double t0_ = 0, t1_ = 10;  // the time range drawn last
  std::vector<double> t_, v_;

  QTreeWidget* tree_ = nullptr;
  QLineEdit* filter_ = nullptr;
  QSplitter* area_ = nullptr;
  QComboBox* window_combo_ = nullptr;
  QLabel* overlay_label_ = nullptr;
  QPushButton* clear_overlay_ = nullptr;
  QPushButton* split_right_ = nullptr;
  QPushButton* split_below_ = nullptr;
  QPushButton* remove_ = nullptr;
};

}  // namespace pingpose::gs::ui

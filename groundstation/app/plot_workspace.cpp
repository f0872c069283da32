#include "plot_workspace.hpp"

#include <qcustomplot.h>

#include <QComboBox>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QMimeData>
#include <QMouseEvent>
#include <QPushButton>
#include <QSplitter>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <limits>

#include "pingpose/gs/plot_fields.hpp"
#include "plot_style.hpp"

namespace pingpose::gs::ui {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr int kMaxMarks = 300;      // per kind and plot: more cannot be told apart
constexpr int kMaxXYPoints = 4000;  // an XY curve is strided down to this many
const QColor kPalette[] = {{31, 119, 180},  {214, 39, 40},  {44, 160, 44},   {255, 127, 14},
                           {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {23, 190, 207},
                           {188, 189, 34},  {127, 127, 127}};
const QColor kEventMark(230, 120, 0, 150);
const QColor kWarningMark(200, 0, 0, 170);
const QColor kCommandMark(30, 90, 200, 170);

class FieldTree : public QTreeWidget {
 public:
  using QTreeWidget::QTreeWidget;

 protected:
  QMimeData* mimeData(const QList<QTreeWidgetItem*>& items) const override {
    for (QTreeWidgetItem* i : items) {
      const QString key = i->data(0, Qt::UserRole).toString();
      if (!key.isEmpty()) return PlotWorkspace::fieldMime(key);
    }
    return nullptr;
  }
  QStringList mimeTypes() const override { return {kFieldMimeType}; }
};

QPen tracePen(const QColor& colour, int alpha = 255) {
  QPen pen(QColor(colour.red(), colour.green(), colour.blue(), alpha), 1.0);
  pen.setCosmetic(true);  // thin cosmetic pens stay on the raster engine's fast path
  return pen;
}

QString formatValue(double v) {
  if (!std::isfinite(v)) return QStringLiteral("-");
  return QString::number(v, 'g', std::abs(v) >= 1000 ? 6 : 4);
}

// The value of series s at agent time t (the sample at or before it), NaN outside.
double valueAt(const TelemetryStore& store, Series s, double t) {
  if (store.empty() || t < store.firstTime()) return kNan;
  std::size_t i = store.lowerBound(t);
  if (i == store.size() || store.time(i) > t) {
    if (i == 0) return kNan;
    --i;
  }
  return store.value(s, i);
}

// The field's key without the "derived." of the fields made for plotting.
QString legendName(const PlotField& f) {
  QString key = QString::fromStdString(f.key);
  if (key.startsWith("derived.")) key.remove(0, 8);
  return key;
}

}  // namespace

struct PlotWorkspace::Trace {
  const PlotField* field = nullptr;
  QCPGraph* graph = nullptr;  // time plot
  QCPCurve* curve = nullptr;  // XY plot
  QCPGraph* overlay_graph = nullptr;
  QCPCurve* overlay_curve = nullptr;
  QCPGraph* dot = nullptr;  // XY: the point at the cursor
};

struct PlotWorkspace::PlotView {
  PlotIndex index;
  PlotKind kind = PlotKind::kTime;
  const PlotField* x = nullptr;
  QCustomPlot* plot = nullptr;
  std::vector<Trace> traces;
  QCPGraph* event_marks = nullptr;
  QCPGraph* warning_marks = nullptr;
  QCPGraph* command_marks = nullptr;
  QCPItemStraightLine* cursor = nullptr;
  int marks = 0;
};

PlotWorkspace::PlotWorkspace(QWidget* parent) : QWidget(parent) {
  auto* outer = new QHBoxLayout(this);
  outer->setContentsMargins(0, 0, 0, 0);
  auto* split = new QSplitter(Qt::Horizontal);
  outer->addWidget(split);

  auto* left = new QWidget;
  auto* lv = new QVBoxLayout(left);
  lv->setContentsMargins(0, 0, 0, 0);
  filter_ = new QLineEdit;
  filter_->setObjectName("fieldFilter");
  filter_->setPlaceholderText(tr("filter fields"));
  filter_->setClearButtonEnabled(true);
  // The buttons in a grid above the tree, so that the workspace is no wider than the plots.
  auto* bar = new QGridLayout;
  bar->setSpacing(2);
  int cell = 0;
  auto button = [&bar, &cell](const QString& text, const char* name, const QString& tip) {
    auto* b = new QPushButton(text);
    b->setObjectName(name);
    b->setToolTip(tip);
    bar->addWidget(b, cell / 2, cell % 2);
    ++cell;
    return b;
  };
  auto* add_time = button(tr("+ Plot"), "addPlotButton", tr("A new time plot at the bottom"));
  auto* add_xy = button(tr("+ XY"), "addXYPlotButton",
                        tr("A new XY plot: the first field dropped on it is its x axis"));
  split_right_ = button(tr("Split |"), "splitRightButton", tr("A new plot right of the selected"));
  split_below_ = button(tr("Split -"), "splitBelowButton", tr("A new plot below the selected"));
  remove_ = button(tr("Remove"), "removePlotButton", tr("Remove the selected plot"));
  window_combo_ = new QComboBox;
  window_combo_->setObjectName("workspaceWindowCombo");
  window_combo_->setToolTip(tr("The time window of the plots"));
  for (const auto& w : kPlotWindows) window_combo_->addItem(tr(w.label), w.seconds);
  bar->addWidget(window_combo_, cell / 2, cell % 2);
  ++cell;
  auto* save = button(tr("Save..."), "saveLayoutButton", tr("Save this layout to a file"));
  auto* load = button(tr("Load..."), "loadLayoutButton", tr("Load a layout file"));
  lv->addLayout(bar);
  lv->addWidget(filter_);
  tree_ = new FieldTree;
  tree_->setObjectName("fieldTree");
  tree_->setColumnCount(2);
  tree_->setHeaderLabels({tr("field (drag to a plot)"), tr("unit")});
  tree_->header()->setStretchLastSection(false);
  tree_->header()->setSectionResizeMode(0, QHeaderView::Stretch);
  tree_->header()->setSectionResizeMode(1, QHeaderView::ResizeToContents);
  tree_->setDragEnabled(true);
  tree_->setDragDropMode(QAbstractItemView::DragOnly);
  tree_->setSelectionMode(QAbstractItemView::SingleSelection);
  lv->addWidget(tree_, 1);
  // The compared run, under the tree.
  auto* overlay_row = new QHBoxLayout;
  overlay_label_ = new QLabel;
  overlay_label_->setObjectName("overlayLabel");
  overlay_label_->setWordWrap(true);
  overlay_row->addWidget(overlay_label_, 1);
  clear_overlay_ = new QPushButton(tr("Clear"));
  clear_overlay_->setObjectName("clearOverlayButton");
  clear_overlay_->setToolTip(tr("Stop drawing the compared run"));
  clear_overlay_->hide();
  overlay_row->addWidget(clear_overlay_);
  lv->addLayout(overlay_row);
  left->setMinimumWidth(150);
  split->addWidget(left);
  buildTree();

  auto* right = new QWidget;
  auto* rv = new QVBoxLayout(right);
  rv->setContentsMargins(0, 0, 0, 0);
  rv->setSpacing(2);
  area_ = new QSplitter(Qt::Vertical);
  area_->setObjectName("plotArea");
  area_->setChildrenCollapsible(false);
  rv->addWidget(area_, 1);
  split->addWidget(right);
  split->setStretchFactor(0, 0);
  split->setStretchFactor(1, 1);
  split->setSizes({160, 900});

  connect(add_time, &QPushButton::clicked, this, [this] { addPlot(PlotKind::kTime); });
  connect(add_xy, &QPushButton::clicked, this, [this] { addPlot(PlotKind::kXY); });
  connect(split_right_, &QPushButton::clicked, this,
          [this] { splitSelected(SplitDirection::kRight); });
  connect(split_below_, &QPushButton::clicked, this,
          [this] { splitSelected(SplitDirection::kBelow); });
  connect(remove_, &QPushButton::clicked, this, &PlotWorkspace::removeSelected);
  connect(window_combo_, &QComboBox::currentIndexChanged, this, [this](int i) {
    if (i >= 0) setWindowSeconds(window_combo_->itemData(i).toDouble());
  });
  connect(save, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getSaveFileName(this, tr("Save plot layout"), QString(),
                                                   tr("Plot layouts (*.yaml)"));
    QString error;
    if (!f.isEmpty() && !saveLayout(f, &error)) QMessageBox::warning(this, tr("Layout"), error);
  });
  connect(load, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, tr("Load plot layout"), QString(),
                                                   tr("Plot layouts (*.yaml);;All files (*)"));
    QString error;
    if (!f.isEmpty() && !loadLayout(f, &error)) QMessageBox::warning(this, tr("Layout"), error);
  });
  connect(clear_overlay_, &QPushButton::clicked, this, [this] { setOverlay(nullptr); });
  connect(filter_, &QLineEdit::textChanged, this, [this](const QString& text) {
    for (QTreeWidgetItemIterator it(tree_); *it; ++it) {
      const QString key = (*it)->data(0, Qt::UserRole).toString();
      if (!key.isEmpty())
        (*it)->setHidden(!text.isEmpty() && !key.contains(text, Qt::CaseInsensitive));
    }
    // Groups without a visible leaf go too.
    for (QTreeWidgetItemIterator it(tree_, QTreeWidgetItemIterator::HasChildren); *it; ++it) {
      bool any = false;
      for (QTreeWidgetItemIterator c(*it); *c && !any; ++c)
        any = *c != *it && !(*c)->data(0, Qt::UserRole).toString().isEmpty() && !(*c)->isHidden();
      (*it)->setHidden(!any);
      if (!text.isEmpty()) (*it)->setExpanded(true);
    }
  });
  connect(tree_, &QTreeWidget::itemDoubleClicked, this, [this](QTreeWidgetItem* item, int) {
    const QString key = item->data(0, Qt::UserRole).toString();
    if (!key.isEmpty()) dropField(selected_, key);
  });

  setPlotLayout(defaultPlotLayout());
}

PlotWorkspace::~PlotWorkspace() = default;

QMimeData* PlotWorkspace::fieldMime(const QString& key) {
  auto* mime = new QMimeData;
  mime->setData(kFieldMimeType, key.toUtf8());
  mime->setText(key);
  return mime;
}

void PlotWorkspace::buildTree() {
  tree_->clear();
  // Groups by the key's components: "pid.roll.p" is pid > roll > p.
  for (const PlotField& f : plotFields()) {
    const QStringList parts = QString::fromStdString(f.key).split('.');
    QTreeWidgetItem* parent = nullptr;
    for (int i = 0; i + 1 < parts.size(); ++i) {
      QTreeWidgetItem* found = nullptr;
      const int n = parent ? parent->childCount() : tree_->topLevelItemCount();
      for (int c = 0; c < n && !found; ++c) {
        QTreeWidgetItem* item = parent ? parent->child(c) : tree_->topLevelItem(c);
        if (item->text(0) == parts[i] && item->data(0, Qt::UserRole).toString().isEmpty())
          found = item;
      }
      if (!found) {
        found = parent ? new QTreeWidgetItem(parent) : new QTreeWidgetItem(tree_);
        found->setText(0, parts[i]);
        found->setFlags(Qt::ItemIsEnabled);
      }
      parent = found;
    }
    auto* leaf = parent ? new QTreeWidgetItem(parent) : new QTreeWidgetItem(tree_);
    leaf->setText(0, parts.back());
    leaf->setText(1, QString::fromStdString(f.unit));
    leaf->setData(0, Qt::UserRole, QString::fromStdString(f.key));
    leaf->setToolTip(0, QString::fromStdString(f.key + ": " + f.doc));
    leaf->setFlags(Qt::ItemIsEnabled | Qt::ItemIsSelectable | Qt::ItemIsDragEnabled);
  }
}

void PlotWorkspace::setPlotLayout(const PlotLayout& layout) {
  layout_ = layout;
  selected_ = std::clamp(selected_, 0, std::max(0, layout_.plotCount() - 1));
  const QSignalBlocker block(window_combo_);
  int choice = -1;
  for (int i = 0; i < window_combo_->count(); ++i)
    if (window_combo_->itemData(i).toDouble() == layout_.window_s) choice = i;
  if (choice < 0) {
    window_combo_->addItem(tr("%1 s").arg(layout_.window_s), layout_.window_s);
    choice = window_combo_->count() - 1;
  }
  window_combo_->setCurrentIndex(choice);
  rebuild();
}

void PlotWorkspace::changed() {
  rebuild();
  emit layoutChanged();
}

void PlotWorkspace::setWindowSeconds(double seconds) {
  if (layout_.window_s == seconds) return;
  layout_.window_s = seconds;
  const QSignalBlocker block(window_combo_);
  for (int i = 0; i < window_combo_->count(); ++i)
    if (window_combo_->itemData(i).toDouble() == seconds) window_combo_->setCurrentIndex(i);
  dirty_ = true;
  emit layoutChanged();
}

void PlotWorkspace::rebuild() {
  plots_.clear();
  while (area_->count() > 0) delete area_->widget(0);
  int n = 0;
  for (std::size_t r = 0; r < layout_.rows.size(); ++r) {
    auto* row = new QSplitter(Qt::Horizontal);
    row->setChildrenCollapsible(false);
    area_->addWidget(row);
    for (std::size_t c = 0; c < layout_.rows[r].size(); ++c, ++n) {
      const PlotSpec& spec = layout_.rows[r][c];
      auto view = std::make_unique<PlotView>();
      view->index = {static_cast<int>(r), static_cast<int>(c)};
      view->kind = spec.kind;
      QCustomPlot* plot = new QCustomPlot;
      plot->setObjectName(QString("workspacePlot%1").arg(n));
      // A value axis' title fits beside its axis rect at this height ("confidence" did not).
      plot->setMinimumSize(100, 130);
      stylePlot(plot, LegendPlace::kTop);
      plot->setAcceptDrops(true);
      plot->installEventFilter(this);
      plot->setInteraction(QCP::iRangeZoom, false);
      view->plot = plot;
      QStringList units;
      auto unit_of = [&units](const PlotField* f) {
        const QString u = QString::fromStdString(f->unit);
        if (!units.contains(u)) units << u;
      };
      int colour = 0;
      for (const std::string& key : spec.fields) {
        const PlotField* f = findPlotField(key);
        if (!f) continue;
        Trace t;
        t.field = f;
        const QColor col = kPalette[colour++ % std::size(kPalette)];
        if (spec.kind == PlotKind::kTime) {
          t.overlay_graph = plot->addGraph();
          t.overlay_graph->setPen(tracePen(col, 90));
          t.overlay_graph->removeFromLegend();
          t.graph = plot->addGraph();
          t.graph->setPen(tracePen(col));
          t.graph->setAdaptiveSampling(true);
        } else {
          t.overlay_curve = new QCPCurve(plot->xAxis, plot->yAxis);
          t.overlay_curve->setPen(tracePen(col, 90));
          t.overlay_curve->removeFromLegend();
          t.curve = new QCPCurve(plot->xAxis, plot->yAxis);
          t.curve->setPen(tracePen(col));
          t.dot = plot->addGraph();
          t.dot->setLineStyle(QCPGraph::lsNone);
          t.dot->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDisc, col, 7));
          t.dot->removeFromLegend();
        }
        unit_of(f);
        view->traces.push_back(t);
      }
      if (spec.kind == PlotKind::kTime) {
        plot->xAxis->setLabel(tr("agent time [s]"));
        auto marks = [plot](const QColor& c, Qt::PenStyle style) {
          QCPGraph* g = plot->addGraph();
          QPen pen(c, 1.0, style);
          pen.setCosmetic(true);
          g->setPen(pen);
          g->removeFromLegend();
          return g;
        };
        view->event_marks = marks(kEventMark, Qt::SolidLine);
        view->warning_marks = marks(kWarningMark, Qt::SolidLine);
        view->command_marks = marks(kCommandMark, Qt::DashLine);
        view->cursor = new QCPItemStraightLine(plot);
        view->cursor->setPen(QPen(QColor(0, 0, 0, 160), 1.0, Qt::DotLine));
        view->cursor->setVisible(false);
      } else {
        view->x = spec.x.empty() ? nullptr : findPlotField(spec.x);
        plot->xAxis->setLabel(view->x ? QString::fromStdString(plotFieldLabel(*view->x))
                                      : tr("x: drop a field"));
      }
      if (view->traces.empty())
        plot->yAxis->setLabel(tr("drop fields"));
      else if (view->traces.size() == 1)
        plot->yAxis->setLabel(QString::fromStdString(plotFieldLabel(*view->traces[0].field)));
      else
        plot->yAxis->setLabel(
            units.size() == 1 && !units[0].isEmpty() ? QString("[%1]").arg(units[0]) : QString());
      row->addWidget(plot);
      plots_.push_back(std::move(view));
    }
  }
  selectPlot(std::clamp(selected_, 0, std::max(0, plotCount() - 1)));
  dirty_ = true;
  updateButtons();
}

void PlotWorkspace::updateButtons() {
  const bool any = plotCount() > 0;
  split_right_->setEnabled(any);
  split_below_->setEnabled(any);
  remove_->setEnabled(any);
}

void PlotWorkspace::selectPlot(int n) {
  selected_ = n;
  for (int i = 0; i < plotCount(); ++i) {
    QCustomPlot* p = plots_[static_cast<std::size_t>(i)]->plot;
    p->axisRect()->setBackground(i == n ? QBrush(QColor(250, 250, 232)) : QBrush(Qt::white));
    p->replot(QCustomPlot::rpQueuedReplot);
  }
}

void PlotWorkspace::addPlot(PlotKind kind) {
  const PlotIndex i = appendPlot(layout_, kind);
  selected_ = layout_.plotCount() - 1;
  (void)i;
  changed();
}

void PlotWorkspace::splitSelected(SplitDirection direction) {
  const auto at = layout_.indexOf(selected_);
  if (!at) return;
  const auto made = splitPlot(layout_, *at, direction);
  if (!made) return;
  // The new plot's row-major number.
  int n = 0;
  for (int r = 0; r < made->row; ++r)
    n += static_cast<int>(layout_.rows[static_cast<std::size_t>(r)].size());
  selected_ = n + made->column;
  changed();
}

void PlotWorkspace::removeSelected() {
  const auto at = layout_.indexOf(selected_);
  if (!at || !removePlot(layout_, *at)) return;
  selected_ = std::max(0, std::min(selected_, layout_.plotCount() - 1));
  changed();
}

bool PlotWorkspace::dropField(int n, const QString& key) {
  const auto at = layout_.indexOf(n);
  if (!at || !addField(layout_, *at, key.toStdString())) return false;
  selected_ = n;
  changed();
  return true;
}

bool PlotWorkspace::saveLayout(const QString& path, QString* error) {
  if (auto e = savePlotLayout(path.toStdString(), layout_)) {
    if (error) *error = QString::fromStdString(*e);
    return false;
  }
  return true;
}

bool PlotWorkspace::loadLayout(const QString& path, QString* error) {
  auto l = loadPlotLayout(path.toStdString());
  if (!l) {
    if (error) *error = QString::fromStdString(l.error());
    return false;
  }
  setPlotLayout(l.value());
  emit layoutChanged();
  return true;
}

void PlotWorkspace::setCursorTime(std::optional<double> t_s) {
  cursor_s_ = t_s;
  dirty_ = true;
}

void PlotWorkspace::setOverlay(std::shared_ptr<const OverlayRun> run) {
  overlay_ = std::move(run);
  overlay_label_->setText(
      overlay_ ? tr("overlay (faint): %1").arg(QString::fromStdString(overlay_->label))
               : QString());
  overlay_label_->setToolTip(overlay_ ? tr("%1, drawn faint, aligned at both runs' first take-off")
                                            .arg(QString::fromStdString(overlay_->path))
                                      : QString());
  clear_overlay_->setVisible(overlay_ != nullptr);
  dirty_ = true;
}

QCustomPlot* PlotWorkspace::plot(int n) const {
  return n >= 0 && n < plotCount() ? plots_[static_cast<std::size_t>(n)]->plot : nullptr;
}

QStringList PlotWorkspace::legendTexts(int n) const {
  QStringList out;
  if (n < 0 || n >= plotCount()) return out;
  QCustomPlot* p = plots_[static_cast<std::size_t>(n)]->plot;
  for (int i = 0; i < p->legend->itemCount(); ++i)
    if (auto* item = qobject_cast<QCPPlottableLegendItem*>(p->legend->item(i)))
      out << item->plottable()->name();
  return out;
}

int PlotWorkspace::markerCount(int n) const {
  return n >= 0 && n < plotCount() ? plots_[static_cast<std::size_t>(n)]->marks : 0;
}

int PlotWorkspace::indexOfPlot(const QObject* plot) const {
  for (int i = 0; i < plotCount(); ++i)
    if (plots_[static_cast<std::size_t>(i)]->plot == plot) return i;
  return -1;
}

bool PlotWorkspace::eventFilter(QObject* watched, QEvent* event) {
  const int n = indexOfPlot(watched);
  if (n < 0) return QWidget::eventFilter(watched, event);
  PlotView& v = *plots_[static_cast<std::size_t>(n)];
  switch (event->type()) {
    case QEvent::DragEnter: {
      auto* e = static_cast<QDragEnterEvent*>(event);
      if (e->mimeData()->hasFormat(kFieldMimeType)) e->acceptProposedAction();
      return true;
    }
    case QEvent::DragMove: {
      auto* e = static_cast<QDragMoveEvent*>(event);
      if (e->mimeData()->hasFormat(kFieldMimeType)) e->acceptProposedAction();
      return true;
    }
    case QEvent::Drop: {
      auto* e = static_cast<QDropEvent*>(event);
      const QString key = QString::fromUtf8(e->mimeData()->data(kFieldMimeType));
      if (!key.isEmpty() && dropField(n, key)) e->acceptProposedAction();
      return true;
    }
    case QEvent::Resize:
      dirty_ = true;  // the legend's entries per row follow the width
      return false;
    case QEvent::MouseButtonPress:
    case QEvent::MouseMove: {
      auto* e = static_cast<QMouseEvent*>(event);
      if (event->type() == QEvent::MouseButtonPress) selectPlot(n);
      if ((e->buttons() & Qt::LeftButton) && v.kind == PlotKind::kTime) {
        const double t = v.plot->xAxis->pixelToCoord(e->position().x());
        setCursorTime(t);
        emit cursorMoved(t);
      }
      return false;
    }
    default:
      return QWidget::eventFilter(watched, event);
  }
}

bool PlotWorkspace::refresh(const GroundSession& session, bool force) {
  const TelemetryStore& store = session.store();
  const bool changed = force || dirty_ || store.version() != drawn_version_ ||
                       session.eventsVersion() != drawn_events_;
  if (!changed) return false;
  drawn_version_ = store.version();
  drawn_events_ = session.eventsVersion();
  dirty_ = false;
  double t1 = 10, t0 = 0;
  if (!store.empty()) {
    t1 = store.lastTime();
    t0 = layout_.window_s > 0 ? t1 - layout_.window_s : store.firstTime();
    if (layout_.window_s <= 0) t1 = std::max(t1, store.firstTime() + 1.0);
  } else if (layout_.window_s > 0) {
    t1 = layout_.window_s;
  }
  t0_ = t0;
  t1_ = t1;
  for (auto& v : plots_) {
    // As many legend entries per row as the plot is wide for (the values make them long).
    const int wrap = std::max(1, v->plot->width() / 300);
    if (v->plot->legend->wrap() != wrap) {
      v->plot->legend->setWrap(wrap);
      v->plot->legend->setFillOrder(QCPLayoutGrid::foColumnsFirst, true);  // re-arranges
    }
    // Tick labels that do not run into each other on a narrow plot.
    v->plot->xAxis->ticker()->setTickCount(std::clamp(v->plot->axisRect()->width() / 70, 2, 8));
    if (v->kind == PlotKind::kTime)
      drawTime(*v, session, t0, t1);
    else
      drawXY(*v, store, t0, t1);
    v->plot->replot(QCustomPlot::rpQueuedReplot);
  }
  return true;
}

void PlotWorkspace::drawTime(PlotView& v, const GroundSession& session, double t0, double t1) {
  const TelemetryStore& store = session.store();
  QCustomPlot* p = v.plot;
  const auto buckets = static_cast<std::size_t>(std::max(200, p->axisRect()->width()));
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  QVector<QCPGraphData> data;
  auto fill = [&](QCPGraph* g, const TelemetryStore& from, Series s, double scale, double shift,
                  double a, double b) {
    from.decimate(s, a, b, buckets, t_, v_);
    data.resize(static_cast<int>(t_.size()));
    for (std::size_t i = 0; i < t_.size(); ++i) {
      const double y = v_[i] * scale;
      data[static_cast<int>(i)] = QCPGraphData(t_[i] + shift, y);
      if (std::isfinite(y)) {
        lo = std::min(lo, y);
        hi = std::max(hi, y);
      }
    }
    g->data()->set(data, true);
  };
  // The overlay is shifted so that both runs' first take-offs fall on the same time.
  const std::optional<double> here = alignmentTime(store);
  const double shift = overlay_ && here ? *here - overlay_->align_s : 0;
  for (Trace& t : v.traces) {
    fill(t.graph, store, t.field->series, t.field->scale, 0, t0, t1);
    if (overlay_)
      fill(t.overlay_graph, overlay_->store, t.field->series, t.field->scale, shift, t0 - shift,
           t1 - shift);
    else
      t.overlay_graph->data()->clear();
    const double at =
        cursor_s_ ? valueAt(store, t.field->series, *cursor_s_) * t.field->scale : kNan;
    QString name = legendName(*t.field);
    if (cursor_s_)
      name += QString(" = %1 %2").arg(formatValue(at), QString::fromStdString(t.field->unit));
    if (t.graph->name() != name) t.graph->setName(name);
  }
  p->xAxis->setRange(t0, t1);
  if (lo <= hi) {
    const double span = std::max(hi - lo, 1e-3);
    p->yAxis->setRange(lo - 0.08 * span, hi + 0.12 * span);
  }
  // Marks: vertical lines from the bottom to the top of the value axis, NaN between them.
  const QCPRange y = p->yAxis->range();
  v.marks = 0;
  auto mark = [&](QVector<QCPGraphData>& out, double t) {
    out.append(QCPGraphData(t, y.lower));
    out.append(QCPGraphData(t, y.upper));
    out.append(QCPGraphData(t, kNan));
    ++v.marks;
  };
  QVector<QCPGraphData> events, warnings, commands;
  const auto& logged = session.events();
  for (auto it = logged.rbegin();
       it != logged.rend() && events.size() / 3 + warnings.size() / 3 < kMaxMarks; ++it) {
    const double t = static_cast<double>(it->event.time_us) * 1e-6;
    if (t < t0) break;
    if (t > t1) continue;
    mark(it->event.severity >= protocol::Severity::kWarning ? warnings : events, t);
  }
  const auto& sent = session.commandMarks();
  for (auto it = sent.rbegin(); it != sent.rend() && commands.size() / 3 < kMaxMarks; ++it) {
    if (it->agent_time_s < t0) break;
    if (it->agent_time_s <= t1) mark(commands, it->agent_time_s);
  }
  // QCPGraph wants its keys sorted.
  auto sorted = [](QVector<QCPGraphData>& d) {
    std::reverse(d.begin(), d.end());
    // Reversed triples (NaN, hi, lo) become (t: NaN first): keys are equal within a triple,
    // so a stable sort by key keeps each line's points together.
    std::stable_sort(d.begin(), d.end(),
                     [](const QCPGraphData& a, const QCPGraphData& b) { return a.key < b.key; });
  };
  sorted(events);
  sorted(warnings);
  sorted(commands);
  v.event_marks->data()->set(events, true);
  v.warning_marks->data()->set(warnings, true);
  v.command_marks->data()->set(commands, true);
  if (cursor_s_) {
    v.cursor->point1->setCoords(*cursor_s_, 0);
    v.cursor->point2->setCoords(*cursor_s_, 1);
  }
  v.cursor->setVisible(cursor_s_.has_value());
}

void PlotWorkspace::drawXY(PlotView& v, const TelemetryStore& store, double t0, double t1) {
  QCustomPlot* p = v.plot;
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  QVector<QCPCurveData> data;
  auto fill = [&](QCPCurve* c, const TelemetryStore& from, const PlotField& y, double a, double b) {
    data.clear();
    if (!v.x || from.empty()) {
      c->data()->clear();
      return;
    }
    const std::size_t i0 = from.lowerBound(a), i1 = from.lowerBound(b + 1e-9);
    const std::size_t stride = std::max<std::size_t>(1, (i1 > i0 ? i1 - i0 : 0) / kMaxXYPoints);
    for (std::size_t i = i0; i < i1; i += stride) {
      const double xv = from.value(v.x->series, i) * v.x->scale;
      const double yv = from.value(y.series, i) * y.scale;
      if (!std::isfinite(xv) || !std::isfinite(yv)) continue;
      data.append(QCPCurveData(static_cast<double>(data.size()), xv, yv));
      xlo = std::min(xlo, xv);
      xhi = std::max(xhi, xv);
      ylo = std::min(ylo, yv);
      yhi = std::max(yhi, yv);
    }
    c->data()->set(data, true);
  };
  const std::optional<double> here = alignmentTime(store);
  const double shift = overlay_ && here ? *here - overlay_->align_s : 0;
  for (Trace& t : v.traces) {
    fill(t.curve, store, *t.field, t0, t1);
    if (overlay_)
      fill(t.overlay_curve, overlay_->store, *t.field, t0 - shift, t1 - shift);
    else
      t.overlay_curve->data()->clear();
    QString name = legendName(*t.field);
    QVector<QCPGraphData> dot;
    if (cursor_s_ && v.x) {
      const double xv = valueAt(store, v.x->series, *cursor_s_) * v.x->scale;
      const double yv = valueAt(store, t.field->series, *cursor_s_) * t.field->scale;
      if (std::isfinite(xv) && std::isfinite(yv)) dot.append(QCPGraphData(xv, yv));
      name += QString(" = %1 %2 at %3 %4")
                  .arg(formatValue(yv), QString::fromStdString(t.field->unit), formatValue(xv),
                       QString::fromStdString(v.x->unit));
    }
    t.dot->data()->set(dot, true);
    if (t.curve->name() != name) t.curve->setName(name);
  }
  if (xlo <= xhi) {
    const double xs = std::max(xhi - xlo, 1e-3), ys = std::max(yhi - ylo, 1e-3);
    p->xAxis->setRange(xlo - 0.08 * xs, xhi + 0.08 * xs);
    p->yAxis->setRange(ylo - 0.08 * ys, yhi + 0.08 * ys);
    // Same unit on both axes (a trajectory): equal scale, so a circle looks like one.
    if (!v.traces.empty() && v.x->unit == v.traces[0].field->unit && p->axisRect()->width() > 0 &&
        p->axisRect()->height() > 0) {
      if (xs / p->axisRect()->width() > ys / p->axisRect()->height())
        p->yAxis->setScaleRatio(p->xAxis, 1.0);
      else
        p->xAxis->setScaleRatio(p->yAxis, 1.0);
    }
  }
}

void PlotWorkspace::replotNow() {
  for (auto& v : plots_) v->plot->replot(QCustomPlot::rpImmediateRefresh);
}

}  // namespace pingpose::gs::ui

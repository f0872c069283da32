#include "plot_style.hpp"

#include <qcustomplot.h>

#include <QFontMetrics>
#include <algorithm>

namespace pingpose::gs::ui {

void stylePlot(QCustomPlot* plot, LegendPlace place) {
  QFont small = plot->font();
  small.setPointSize(9);
  for (QCPAxis* axis : {plot->xAxis, plot->yAxis}) {
    axis->setLabelFont(small);
    axis->setTickLabelFont(small);
    axis->setLabelPadding(3);
  }
  // Auto margins on every side; the minimum lines up the plots of a column.
  plot->axisRect()->setAutoMargins(QCP::msAll);
  plot->axisRect()->setMinimumMargins(QMargins(kPlotLeftMargin, 4, 4, 0));
  // The legend in its own layout cell right of the axis rect: it covers no data.
  plot->legend->setVisible(true);
  plot->legend->setFont(small);
  plot->legend->setBrush(Qt::NoBrush);
  plot->legend->setBorderPen(Qt::NoPen);
  plot->legend->setRowSpacing(-3);
  plot->legend->setMargins(QMargins(2, 2, 2, 2));
  if (plot->axisRect()->insetLayout()->elements(false).contains(plot->legend)) {
    plot->axisRect()->insetLayout()->take(plot->legend);
    if (place == LegendPlace::kRight) {
      plot->plotLayout()->addElement(0, 1, plot->legend);
      plot->plotLayout()->setColumnStretchFactor(1, 0.001);
      plot->legend->setMaximumSize(230, QWIDGETSIZE_MAX);
    } else {
      plot->plotLayout()->insertRow(0);
      plot->plotLayout()->addElement(0, 0, plot->legend);
      plot->plotLayout()->setRowStretchFactor(0, 0.001);
      plot->plotLayout()->setRowSpacing(0);
      plot->legend->setFillOrder(QCPLayoutGrid::foColumnsFirst);
      plot->legend->setWrap(3);
      plot->legend->setColumnSpacing(12);
    }
  }
  plot->setPlottingHint(QCP::phFastPolylines, true);
  // Up to two points per pixel column: antialiasing them costs more than it shows.
  plot->setNotAntialiasedElements(QCP::aePlottables);
}

QString axisTitleClipping(const QCustomPlot* plot) {
  const QCPAxis* y = plot->yAxis;
  const QCPAxisRect* rect = plot->axisRect();
  if (!y->label().isEmpty()) {
    const QFontMetrics label(y->labelFont());
    const int length = label.horizontalAdvance(y->label());
    if (length > rect->height())
      return QString("'%1' is %2 px long, its axis %3 px high")
          .arg(y->label())
          .arg(length)
          .arg(rect->height());
    const QFontMetrics ticks(y->tickLabelFont());
    int widest = 0;
    for (const QString& t : y->tickVectorLabels())
      widest = std::max(widest, ticks.horizontalAdvance(t));
    const int needed = y->tickLengthOut() + y->tickLabelPadding() + widest + y->labelPadding() +
                       label.height() + y->padding();
    if (rect->left() - plot->plotLayout()->outerRect().left() < needed)
      return QString("'%1' needs a %2 px margin, has %3 px")
          .arg(y->label())
          .arg(needed)
          .arg(rect->left() - plot->plotLayout()->outerRect().left());
  }
  return {};
}

bool legendOutsideData(const QCustomPlot* plot) {
  if (!plot->legend->visible()) return true;
  return !plot->legend->outerRect().intersects(plot->axisRect()->rect());
}

}  // namespace pingpose::gs::ui

#include "step_overlay_view.hpp"

#include <qcustomplot.h>

#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QVBoxLayout>

namespace pingpose::gs::ui {

namespace {
QString figures(const StepTrace& t, const char* which) {
  const StepResponse& s = t.step;
  const bool yaw = s.axis == ErrorAxis::kYaw;
  const double k = yaw ? 180.0 / 3.14159265358979323846 : 100.0;  // deg or cm
  QString text = QString("%1: %2 -> %3 %4 at %5 s")
                     .arg(which)
                     .arg(s.from * k, 0, 'f', 1)
                     .arg(s.to * k, 0, 'f', 1)
                     .arg(yaw ? "deg" : "cm")
                     .arg(s.step_time_s, 0, 'f', 1);
  auto opt = [](const std::optional<double>& v, const char* unit) {
    return v ? QString::number(*v, 'f', 2) + unit : QString("-");
  };
  text += QString(", rise %1, overshoot %2, settling %3")
              .arg(opt(s.rise_time_s, " s"), opt(s.overshoot_percent, " %"),
                   opt(s.settling_time_s, " s"));
  return text;
}
}  // namespace

StepOverlayView::StepOverlayView(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  auto* top = new QHBoxLayout;
  top->addWidget(new QLabel(tr("Step response before / after the last gain change, axis")));
  axis_ = new QComboBox;
  axis_->setObjectName("overlayAxis");
  for (const char* a : {"x", "y", "z", "yaw"}) axis_->addItem(a);
  top->addWidget(axis_);
  top->addStretch(1);
  layout->addLayout(top);
  plot_ = new QCustomPlot;
  plot_->setMinimumHeight(150);
  QFont small = plot_->font();
  small.setPointSize(8);
  plot_->xAxis->setLabel(tr("time since the step [s]"));
  plot_->yAxis->setLabel(tr("fraction of the step"));
  for (QCPAxis* a : {plot_->xAxis, plot_->yAxis}) {
    a->setLabelFont(small);
    a->setTickLabelFont(small);
  }
  auto* before = plot_->addGraph();
  before->setName(tr("before"));
  before->setPen(QPen(QColor(150, 150, 150), 2));
  auto* after = plot_->addGraph();
  after->setName(tr("after"));
  after->setPen(QPen(QColor(148, 52, 170), 2));
  auto* target = new QCPItemStraightLine(plot_);
  target->point1->setCoords(0, 1);
  target->point2->setCoords(1, 1);
  target->setPen(QPen(QColor(214, 39, 40), 1, Qt::DashLine));
  plot_->legend->setVisible(true);
  plot_->legend->setFont(small);
  plot_->axisRect()->insetLayout()->setInsetAlignment(0, Qt::AlignRight | Qt::AlignBottom);
  plot_->xAxis->setRange(0, 6);
  plot_->yAxis->setRange(-0.1, 1.4);
  layout->addWidget(plot_, 1);
  summary_ = new QLabel;
  summary_->setObjectName("overlaySummary");
  summary_->setWordWrap(true);
  layout->addWidget(summary_);
  connect(axis_, &QComboBox::currentIndexChanged, this, [this](int i) {
    overlay_.setAxis(static_cast<ErrorAxis>(i));
    dirty_ = true;
  });
}

int StepOverlayView::pointCount(int graph) const {
  return plot_->graph(graph)->dataCount();
}

QString StepOverlayView::summary() const {
  return summary_->text();
}

bool StepOverlayView::refresh(const GroundSession& session) {
  const auto& changes = session.gainChanges();
  std::optional<double> newest;
  if (!changes.empty()) newest = static_cast<double>(changes.back().time_us) * 1e-6;
  if (!overlay_.update(session.store(), newest) && !dirty_) return false;
  dirty_ = false;
  QStringList lines;
  const std::optional<StepTrace>* traces[2] = {&overlay_.before(), &overlay_.after()};
  for (int g = 0; g < 2; ++g) {
    const auto& t = *traces[g];
    if (!t) {
      plot_->graph(g)->data()->clear();
      continue;
    }
    plot_->graph(g)->setData(QVector<double>(t->t_s.begin(), t->t_s.end()),
                             QVector<double>(t->progress.begin(), t->progress.end()), true);
    lines << figures(*t, g == 0 ? "before" : "after");
  }
  if (!newest) lines << tr("no gain change yet: the latest step is \"before\"");
  summary_->setText(lines.join("\n"));
  plot_->replot(QCustomPlot::rpQueuedReplot);
  return true;
}

}  // namespace pingpose::gs::ui

#include "camera_view.hpp"

#include <QPainter>
#include <QPainterPath>

namespace pingpose::gs::ui {

CameraView::CameraView(QWidget* parent) : QWidget(parent) {
  setMinimumSize(240, 180);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

bool CameraView::setThumbnail(const protocol::Thumbnail& thumbnail,
                              const protocol::StateMessage* state, const RigModel& rig) {
  QImage img;
  if (!img.loadFromData(thumbnail.jpeg.data(), static_cast<int>(thumbnail.jpeg.size()), "JPEG")) {
    ++failed_;
    return false;
  }
  ++decoded_;
  image_ = img;
  have_state_ = state != nullptr;
  if (state) {
    overlay_ = computeOverlay(*state, rig, image_.width(), image_.height());
    age_s_ = (static_cast<double>(thumbnail.time_us) - static_cast<double>(state->time_us)) * 1e-6;
  } else {
    overlay_ = {};
  }
  update();
  return true;
}

void CameraView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(24, 24, 28));
  p.setRenderHint(QPainter::Antialiasing);
  if (image_.isNull()) {
    p.setPen(QColor(200, 200, 200));
    p.drawText(rect(), Qt::AlignCenter, tr("no camera thumbnail yet"));
    return;
  }
  // Fit with the aspect ratio kept, leaving a strip at the bottom for the text.
  const int text_h = 22;
  const QRectF area(0, 0, width(), height() - text_h);
  const double s = std::min(area.width() / image_.width(), area.height() / image_.height());
  const QRectF target((area.width() - image_.width() * s) / 2,
                      (area.height() - image_.height() * s) / 2, image_.width() * s,
                      image_.height() * s);
  p.drawImage(target, image_);
  // Thumbnail pixel centres -> widget coordinates.
  auto map = [&](const Eigen::Vector2d& uv) {
    return QPointF(target.left() + (uv.x() + 0.5) * s, target.top() + (uv.y() + 0.5) * s);
  };
  static const char* kNames[4] = {"L", "M", "R", "S"};
  QFont f = font();
  f.setPointSize(9);
  f.setBold(true);
  p.setFont(f);
  if (overlay_.reprojected_valid) {
    QPen pen(QColor(255, 0, 255), 1.5);
    p.setPen(pen);
    QPainterPath outline;
    // The pattern's board: L - M - R and M - S, as the balls are mounted.
    outline.moveTo(map(overlay_.reprojected_px[0]));
    outline.lineTo(map(overlay_.reprojected_px[1]));
    outline.lineTo(map(overlay_.reprojected_px[2]));
    outline.moveTo(map(overlay_.reprojected_px[1]));
    outline.lineTo(map(overlay_.reprojected_px[3]));
    p.drawPath(outline);
    for (int i = 0; i < 4; ++i) {
      const QPointF c = map(overlay_.reprojected_px[i]);
      p.drawLine(c + QPointF(-7, 0), c + QPointF(7, 0));
      p.drawLine(c + QPointF(0, -7), c + QPointF(0, 7));
    }
  }
  if (overlay_.measured_valid) {
    p.setPen(QPen(QColor(0, 255, 90), 2));
    p.setBrush(Qt::NoBrush);
    for (int i = 0; i < 4; ++i) {
      const QPointF c = map(overlay_.measured_px[i]);
      p.drawEllipse(c, 9, 9);
      p.drawText(c + QPointF(11, -6), kNames[i]);
    }
  }
  // Legend and confidence.
  const QRectF strip(0, height() - text_h, width(), text_h);
  p.fillRect(strip, QColor(40, 40, 46));
  f.setBold(false);
  f.setPointSize(10);
  p.setFont(f);
  const double c = overlay_.confidence;
  const QColor conf_colour = c >= 0.8   ? QColor(90, 220, 120)
                             : c >= 0.5 ? QColor(240, 200, 60)
                                        : QColor(255, 90, 90);
  p.setPen(conf_colour);
  p.drawText(strip.adjusted(8, 0, 0, 0), Qt::AlignVCenter | Qt::AlignLeft,
             have_state_ ? tr("confidence %1").arg(c, 0, 'f', 2) : tr("no state for this frame"));
  p.setPen(QColor(200, 200, 200));
  p.drawText(strip.adjusted(0, 0, -8, 0), Qt::AlignVCenter | Qt::AlignRight,
             tr("%1x%2   ○ detected   + reprojected").arg(image_.width()).arg(image_.height()));
}

}  // namespace pingpose::gs::ui

#include "stale_overlay.hpp"

#include <QEvent>
#include <QPainter>

namespace pingpose::gs::ui {

StaleOverlay::StaleOverlay(QWidget* target, QString caption)
    : QWidget(target), caption_(std::move(caption)) {
  setAttribute(Qt::WA_TransparentForMouseEvents);  // the view underneath stays usable
  setObjectName("staleOverlay");
  target->installEventFilter(this);
  setGeometry(target->rect());
  hide();
}

void StaleOverlay::setStale(bool stale) {
  if (stale == isVisible()) return;
  setGeometry(parentWidget()->rect());
  setVisible(stale);
  if (stale) raise();
}

bool StaleOverlay::eventFilter(QObject* watched, QEvent* event) {
  if (watched == parentWidget() && event->type() == QEvent::Resize)
    setGeometry(parentWidget()->rect());
  return QWidget::eventFilter(watched, event);
}

void StaleOverlay::paintEvent(QPaintEvent*) {
  QPainter p(this);
  QColor veil = palette().color(QPalette::Window);
  veil.setAlpha(170);
  p.fillRect(rect(), veil);
  QFont f = font();
  f.setBold(true);
  f.setPointSizeF(f.pointSizeF() * 1.3);
  p.setFont(f);
  p.setPen(QColor(200, 30, 30));
  p.drawText(rect().adjusted(8, 8, -8, -8), Qt::AlignHCenter | Qt::AlignTop | Qt::TextWordWrap,
             caption_);
}

}  // namespace pingpose::gs::ui

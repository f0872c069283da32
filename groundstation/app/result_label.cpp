#include "result_label.hpp"

#include <QResizeEvent>

namespace pingpose::gs::ui {

ResultLabel::ResultLabel(QWidget* parent) : QLabel(parent) {
  setWordWrap(false);
  setTextFormat(Qt::PlainText);
  // Ignored: the layout gives the width, the text does not take it.
  setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
}

void ResultLabel::setResult(const QString& text, const QColor& colour) {
  full_ = text;
  setToolTip(text);
  setStyleSheet(colour.isValid()
                    ? QString("QLabel { color: %1; font-weight: bold; }").arg(colour.name())
                    : QString());
  updateElided();
}

QSize ResultLabel::sizeHint() const {
  return {120, fontMetrics().height() + 4};
}

QSize ResultLabel::minimumSizeHint() const {
  return {40, fontMetrics().height() + 4};
}

void ResultLabel::resizeEvent(QResizeEvent* event) {
  QLabel::resizeEvent(event);
  updateElided();
}

void ResultLabel::updateElided() {
  const QString shown = fontMetrics().elidedText(full_, Qt::ElideRight, std::max(0, width() - 2));
  if (text() != shown) QLabel::setText(shown);
}

}  // namespace pingpose::gs::ui

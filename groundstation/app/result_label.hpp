#pragma once
// A one-line label for a command's latest answer: never wraps and never asks for more room
// than it has (a long rejection reason is elided, the whole text is in its tooltip), so an
// answer arriving never moves the buttons beside or below it.
#include <QLabel>

namespace pingpose::gs::ui {

class ResultLabel : public QLabel {
  Q_OBJECT
 public:
  explicit ResultLabel(QWidget* parent = nullptr);
  // The answer; shown elided to the label's width, whole in the tooltip. Empty clears it.
  void setResult(const QString& text, const QColor& colour = {});
  const QString& fullText() const { return full_; }
  QSize sizeHint() const override;
  QSize minimumSizeHint() const override;

 protected:
  void resizeEvent(QResizeEvent* event) override;

 private:
  void updateElided();
  QString full_;
};

}  // namespace pingpose::gs::ui

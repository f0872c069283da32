#pragma once
// A translucent grey veil with a caption over another widget (it follows the widget's size),
// shown while what the widget draws is stale: during LINK LOST the plots, the camera frame
// and the trajectory keep the last data, greyed out, so nobody reads them as live.
#include <QWidget>

namespace pingpose::gs::ui {

class StaleOverlay : public QWidget {
  Q_OBJECT
 public:
  // Covers target (becomes its child); hidden until setStale(true).
  StaleOverlay(QWidget* target, QString caption);
  void setStale(bool stale);
  bool stale() const { return isVisible(); }

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;
  void paintEvent(QPaintEvent* event) override;

 private:
  QString caption_;
};

}  // namespace pingpose::gs::ui

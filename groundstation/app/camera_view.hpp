#pragma once
// The latest camera thumbnail with the detected markers (circles) and the pattern
// reprojected from the estimated pose (crosses), both from the state message nearest in
// time to the thumbnail, and the pose confidence.
#include <QImage>
#include <QWidget>

#include "pingpose/gs/reprojection.hpp"

namespace pingpose::gs::ui {

class CameraView : public QWidget {
  Q_OBJECT
 public:
  explicit CameraView(QWidget* parent = nullptr);
  // Decodes the JPEG; false (and the previous image kept) when it does not decode.
  bool setThumbnail(const protocol::Thumbnail& thumbnail, const protocol::StateMessage* state,
                    const RigModel& rig);
  bool hasImage() const { return !image_.isNull(); }
  const ThumbnailOverlay& overlay() const { return overlay_; }
  QSize sizeHint() const override { return {360, 270}; }

 protected:
  void paintEvent(QPaintEvent* event) override;

 private:
  QImage image_;
  ThumbnailOverlay overlay_;
  bool have_state_ = false;
  double age_s_ = 0;
  std::uint64_t decoded_ = 0, failed_ = 0;
};

}  // namespace pingpose::gs::ui

#pragma once
// The projector output: a frameless, full-screen window on a chosen screen that draws pattern
// pixels 1:1 in device pixels (no scaling, no smoothing), hides the cursor and reports when each
// frame has been presented. With a single screen it is a normal preview window on the main screen.

#include <QImage>
#include <QPointer>
#include <QWidget>
#include <memory>

#include "core/devices/device.h"

#include "core/patterns/sequence.h"

class QScreen;

namespace fringe::ui {

struct ScreenInfo {
  QString name;
  QRect geometry;     ///< logical coordinates on the virtual desktop
  QSize device_size;  ///< pixels (geometry × device pixel ratio)
  QString Label() const;  ///< "HDMI-1 1920x1080 at (1920, 0)"
};

class ProjectorWindow;

/// A projector that also shows each pattern on `window` (queued, never blocking the worker), so the
/// operator sees what the device projects.
std::shared_ptr<devices::Projector> MakeMirroringProjector(std::shared_ptr<devices::Projector> inner,
                                                           QPointer<ProjectorWindow> window);

/// The connected screens, in QGuiApplication order.
QList<ScreenInfo> ListScreens();

class ProjectorWindow;
class ProjectorWindow : public QWidget {
  Q_OBJECT
 public:
  explicit ProjectorWindow(QWidget* parent = nullptr);

  /// Full screen on `screen`; nullptr or the main window's own screen with only one screen
  /// available gives the preview mode.
  void placeOn(QScreen* screen);
  bool isPreview() const { return preview_; }

  /// Shows frame `index` of `sequence` (rendered by core/patterns) and emits framePresented once
  /// it is on screen.
  void showFrame(const patterns::PatternSequence& sequence, int index);
  /// The image being shown (8-bit grey, projector resolution).
  const QImage& frame() const { return frame_; }
  int frameIndex() const { return index_; }

 signals:
  void framePresented(int index);
  void closed();  ///< hidden (Esc, the window's close button, or the studio's toggle)

 protected:
  void paintEvent(QPaintEvent*) override;
  void keyPressEvent(QKeyEvent* e) override;  ///< Esc closes the window
  void hideEvent(QHideEvent* e) override;

 private:
  QImage frame_;
  int index_ = -1;
  bool preview_ = true;
  bool pending_present_ = false;
};

}  // namespace fringe::ui

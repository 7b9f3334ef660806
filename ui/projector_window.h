#pragma once
// The projector output: a frameless, full-screen window on a chosen screen that draws pattern
// pixels 1:1 in device pixels (no scaling, no smoothing), hides the cursor and reports when each
// frame has been presented. With a single screen it is a normal preview window on the main screen.
//
// Presentation is counted, not timed: with OpenGL the window draws on a QOpenGLWidget and a frame
// counts as presented when the swap that carries it has returned (frameSwapped; with a
// vsynced swap, when the display has taken it). Without OpenGL (Qt's offscreen platform in
// tests) it falls back to "painted and flushed". A real camera's scan drives the window through
// MakeWindowProjector: each Show() returns once its frame was presented.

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
/// operator sees what the device projects (the virtual scanner, a recording, the fake camera).
std::shared_ptr<devices::Projector> MakeMirroringProjector(std::shared_ptr<devices::Projector> inner,
                                                           QPointer<ProjectorWindow> window);

/// The projector window as the projector of a real camera, `width`×`height` pixels (the
/// calibration's projector). Show() hands the frame to the window on the GUI thread and returns
/// once the window presented it, then calls `inner` (may be null) — never blocking the GUI
/// thread. It fails, naming the cause, when the window is hidden or closed (Esc, its screen was
/// removed) or presents nothing within `timeout_ms`. Interrupt() (from another thread) makes a
/// waiting Show(), and every later one, return kCancelled at once: the GUI thread calls it
/// before it waits for the thread that shows (the live preview's stop()).
std::shared_ptr<devices::Projector> MakeWindowProjector(QPointer<ProjectorWindow> window, int width, int height,
                                                        std::shared_ptr<devices::Projector> inner = nullptr,
                                                        int timeout_ms = 3000);

/// The connected screens, in QGuiApplication order.
QList<ScreenInfo> ListScreens();

class ProjectorWindow : public QWidget {
  Q_OBJECT
 public:
  explicit ProjectorWindow(QWidget* parent = nullptr);

  /// Full screen on `screen`; nullptr or the main window's own screen with only one screen
  /// available gives the preview mode. The window closes itself when that screen is removed.
  void placeOn(QScreen* screen);
  bool isPreview() const { return preview_; }

  /// Shows frame `index` of `sequence` (rendered by core/patterns) and emits framePresented once
  /// it is on screen. Returns the frame's serial number (see presentedSerial()).
  quint64 showFrame(const patterns::PatternSequence& sequence, int index);
  /// The image being shown (8-bit grey, projector resolution).
  const QImage& frame() const { return frame_; }
  int frameIndex() const { return index_; }
  /// The sequence of the frame shown last (null before the first).
  std::shared_ptr<const patterns::PatternSequence> shownSequence() const { return sequence_; }
  /// The serial of the newest frame presented; frames shown later have larger serials.
  quint64 presentedSerial() const { return presented_serial_; }
  /// Presentations counted so far (frame swaps with OpenGL).
  quint64 presentedCount() const { return presented_count_; }
  /// "frame swaps" (OpenGL) or "paint events" (no OpenGL on this platform).
  QString presentationMode() const;

 signals:
  void framePresented(int index);
  void closed();  ///< hidden (Esc, the window's close button, its screen removed, the studio's toggle)

 protected:
  void keyPressEvent(QKeyEvent* e) override;  ///< Esc closes the window
  void hideEvent(QHideEvent* e) override;

 private:
  friend class ProjectorCanvasGl;
  friend class ProjectorCanvasRaster;
  void Paint(QPainter& p, const QSize& size, qreal device_pixel_ratio);
  void Presented(quint64 serial);

  QWidget* canvas_ = nullptr;
  bool gl_ = false;
  QImage frame_;
  std::shared_ptr<const patterns::PatternSequence> sequence_;
  int index_ = -1;
  bool preview_ = true;
  QPointer<QScreen> screen_;
  quint64 serial_ = 0;            ///< of the frame last given to showFrame
  quint64 painted_serial_ = 0;    ///< of the frame last drawn
  quint64 presented_serial_ = 0;  ///< of the frame last presented
  quint64 presented_count_ = 0;
};

}  // namespace fringe::ui

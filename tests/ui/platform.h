#pragma once
// GUI tests choose their Qt platform themselves, whatever the caller's environment says (an
// exported QT_QPA_PLATFORM=offscreen would otherwise crash the OpenGL tests in rhiFlush).
#include <QByteArray>
#include <QtGlobal>

namespace fringe::test {

/// "xcb" for tests that render OpenGL (they run under xvfb-run, which provides DISPLAY);
/// "offscreen" (optionally with a screens config file) for widget-only tests.
inline void UseQtPlatform(const char* platform) {
  qputenv("QT_QPA_PLATFORM", QByteArray(platform));
}

}  // namespace fringe::test

#pragma once
// GUI tests choose their Qt platform themselves, whatever the caller's environment says (an
// exported QT_QPA_PLATFORM=offscreen would otherwise crash the OpenGL tests in rhiFlush).
#include <QByteArray>
#include <QtGlobal>

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>
#endif

namespace fringe::test {

/// "xcb" for tests that render OpenGL (they run under xvfb-run, which provides DISPLAY);
/// "offscreen" (optionally with a screens config file) for widget-only tests.
inline void UseQtPlatform(const char* platform) {
  qputenv("QT_QPA_PLATFORM", QByteArray(platform));
#if defined(__SANITIZE_ADDRESS__)
  // Under LeakSanitizer (scripts/sanitize.sh): Mesa unloads its driver before the leak check, so
  // what the driver never frees shows as "<unknown module>" and no suppression can name it. Kept
  // mapped, it is attributed to swrast_dri.so (tests/sanitizers/lsan.supp).
  (void)dlopen("/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so", RTLD_LAZY | RTLD_NODELETE);
#endif
}

}  // namespace fringe::test

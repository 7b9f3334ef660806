// fringe-studio: the desktop studio. Parses, sets the GL format before QApplication, runs.
#include <QApplication>
#include <QCommandLineParser>
#include <QOpenGLContext>
#include <QSurfaceFormat>
#include <exception>
#include <iostream>
#include <string>

#ifndef FRINGE_VERSION
#define FRINGE_VERSION "0.1.0"
#endif

#include "core/base/memory.h"
#include "ui/main_window.h"
#include "ui/screenshots.h"

namespace {

const char* kUsage =
    "Usage: fringe-studio [options]\n"
    "Fringe Studio: structured-light 3D scanning (needs a display with OpenGL 3.2).\n\n"
    "  --device NAME       virtual | folder (default: the last one used)\n"
    "  --preset NAME       virtual scanner scene (fringe simulate --list)\n"
    "  --source DIR        capture folder for --device folder\n"
    "  --screenshots DIR   scan, save a screenshot of every tab into DIR, quit\n"
    "  -h, --help          this text\n"
    "  -v, --version       the version\n";

// The studio's 3D view is an OpenGL widget: without an OpenGL context (Qt's offscreen or
// minimal platforms, a remote session without GLX) it cannot run, and says so.
bool HasOpenGL() {
  const QString platform = QGuiApplication::platformName();
  if (platform == "offscreen" || platform == "minimal") return false;
  QOpenGLContext context;
  return context.create();
}

}  // namespace

int main(int argc, char** argv) {
  // --help and --version need no display (QApplication would abort without one).
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (a == "-v" || a == "--version") {
      std::cout << "fringe-studio " << FRINGE_VERSION << "\n";
      return 0;
    }
  }
  fringe::base::TuneAllocatorForLargeImages();
  QSurfaceFormat format;  // what VTK's OpenGL2 backend needs, set before the first context
  format.setRenderableType(QSurfaceFormat::OpenGL);
  format.setVersion(3, 2);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setDepthBufferSize(24);
  format.setStencilBufferSize(8);
  format.setSamples(0);
  QSurfaceFormat::setDefaultFormat(format);
  QApplication app(argc, argv);
  QApplication::setOrganizationName("FringeStudio");
  QApplication::setApplicationName("fringe-studio");
  QApplication::setApplicationVersion(FRINGE_VERSION);
  if (!HasOpenGL()) {
    std::cerr << "fringe-studio: needs OpenGL 3.2 for its 3D view, and the Qt platform '"
              << QGuiApplication::platformName().toStdString()
              << "' provides none (run it on a desktop, or under Xvfb with Mesa: xvfb-run fringe-studio; "
                 "for batch work use the fringe command line)\n";
    return 1;
  }
  QCommandLineParser cli;
  cli.setApplicationDescription("Fringe Studio: structured-light 3D scanning");
  cli.addHelpOption();
  QCommandLineOption device("device", "virtual | folder", "name", "virtual");
  QCommandLineOption preset("preset", "virtual scanner scene", "name", "plane500");
  QCommandLineOption source("source", "capture folder for --device folder", "dir");
  QCommandLineOption shots("screenshots", "scan, save a screenshot of every tab into DIR, quit", "dir");
  cli.addOptions({device, preset, source, shots});
  cli.process(app);
  try {
    fringe::ui::StudioOptions o;
    o.device = cli.value(device);
    o.source = o.device == "folder" ? cli.value(source) : cli.value(preset);
    o.device_from_settings = !cli.isSet(device) && !cli.isSet(preset) && !cli.isSet(source);
    o.use_settings = !cli.isSet(shots);
    fringe::ui::MainWindow w(o);
    w.show();
    if (cli.isSet(shots)) {
      w.setUnsavedPrompt([] { return QMessageBox::Discard; });
      fringe::ui::TakeScreenshots(&w, cli.value(shots), [](int code) { QApplication::exit(code); });
    }
    return app.exec();
  } catch (const std::exception& e) {
    std::cerr << "fringe-studio: internal error: " << e.what() << "\n";
    return 3;
  }
}

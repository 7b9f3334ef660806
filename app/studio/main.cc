// fringe-studio: the desktop studio. Parses, sets the GL format before QApplication, runs.
#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>
#include <exception>
#include <iostream>

#include "core/base/memory.h"
#include "ui/main_window.h"
#include "ui/screenshots.h"

int main(int argc, char** argv) {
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

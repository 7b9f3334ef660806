#include "ui/screenshots.h"

#include <QDir>
#include <QTabWidget>
#include <QTimer>

#include "ui/main_window.h"
#include "ui/map_view.h"
#include "ui/vtk_view.h"

namespace fringe::ui {

namespace {

QString Slug(QString s) {
  s = s.toLower();
  s.replace(QString::fromUtf8("γ"), "gamma");
  for (QChar& c : s)
    if (!c.isLetterOrNumber()) c = '_';
  return s;
}

}  // namespace

void TakeScreenshots(MainWindow* w, const QString& dir, std::function<void(int)> done) {
  QDir().mkpath(dir);
  // 1. scan (the map tabs then show the scan's maps); 2. save each map tab with a probe in the
  // middle; 3. save the 3D view.
  w->setLivePreview(false);
  auto next = std::make_shared<std::function<void(int)>>();
  *next = [w, dir, done, next](int tab) {
    w->tabs()->setCurrentIndex(tab);
    const bool last = tab == w->tabs()->count() - 1;
    if (last) w->view3d()->update();
    QTimer::singleShot(last ? 1000 : 500, w, [w, dir, done, next, tab, last] {
      MapView* v = w->mapView(w->tabs()->tabText(tab));
      if (v && !v->map().empty()) v->probe(v->map().cols / 2, v->map().rows / 2);
      const QString file = dir + "/studio_" + Slug(w->tabs()->tabText(tab)) + ".png";
      if (!w->grab().save(file)) {
        done(1);
        return;
      }
      if (last) done(0);
      else (*next)(tab + 1);
    });
  };
  QObject::connect(w, &MainWindow::scanAdded, w, [next](int) { (*next)(0); });
  QTimer::singleShot(1500, w, [w, done] {
    if (!w->startScan()) done(1);
  });
}

}  // namespace fringe::ui

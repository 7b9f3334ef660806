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
  auto shots = std::make_shared<int>(0);
  // 1. live preview: wait for maps, save each map tab; 2. scan; 3. save the 3D view.
  QObject::connect(w, &MainWindow::scanAdded, w, [w, dir, done, shots](int) {
    QTimer::singleShot(1500, w, [w, dir, done, shots] {
      w->tabs()->setCurrentIndex(w->tabs()->count() - 1);
      w->view3d()->update();
      QTimer::singleShot(800, w, [w, dir, done, shots] {
        const bool ok = w->grab().save(dir + "/studio_3d_view.png");
        done(ok ? 0 : 1);
      });
    });
  });
  w->setLivePreview(true);
  auto next = std::make_shared<std::function<void(int)>>();
  *next = [w, dir, done, next](int tab) {
    if (tab >= w->tabs()->count() - 1) {
      w->startScan();
      return;
    }
    w->tabs()->setCurrentIndex(tab);
    QTimer::singleShot(1200, w, [w, dir, done, next, tab] {
      MapView* v = w->mapView(w->tabs()->tabText(tab));
      if (v && !v->map().empty()) v->probe(v->map().cols / 2, v->map().rows / 2);
      const QString file = dir + "/studio_" + Slug(w->tabs()->tabText(tab)) + ".png";
      if (!w->grab().save(file)) {
        done(1);
        return;
      }
      (*next)(tab + 1);
    });
  };
  QTimer::singleShot(2500, w, [next] { (*next)(0); });
}

}  // namespace fringe::ui

#pragma once
// Drives a studio window through a virtual scan and saves a screenshot of every map tab and of
// the 3D view, the rig wizard, a 3-image scan (step-markers) and Live 3D on the moving sphere
// (scripts/screenshots.sh; docs/screenshots/). Returns through `done` with 0 on success.

#include <QString>
#include <functional>

namespace fringe::ui {

class MainWindow;

void TakeScreenshots(MainWindow* window, const QString& dir, std::function<void(int exit_code)> done);

}  // namespace fringe::ui

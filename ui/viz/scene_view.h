#pragma once
// The 3D scene of the studio, in VTK and without Qt: scans as actors (points or triangles) with a
// colour mode, orientation axes, a bounding-box grid with its size readout, point picking and
// two-point distance measurement, standard views. The Qt widget (ui/vtk_view.h) shows it; tests
// render it offscreen (RenderImage) and compare with a baseline.
//
//   viz::SceneView scene;
//   int id = scene.AddScan(mesh);          // shared_ptr<const TriangleMesh>
//   scene.SetColorMode(id, viz::ColorMode::kDepth);
//   scene.SetStandardView(viz::StandardView::kFront);
//   cv::Mat rgb = scene.RenderImage(800, 600);

#include <opencv2/core.hpp>
#include <vtkSmartPointer.h>

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "core/geometry/point_cloud.h"
#include "ui/viz/poly_data.h"

class vtkActor;
class vtkAxesActor;
class vtkCubeAxesActor;
class vtkPolyData;
class vtkRenderer;
class vtkRenderWindow;
class vtkTextActor;
class vtkScalarBarActor;
class vtkActor2D;

namespace fringe::viz {

/// How meshes are drawn (clouds are always points).
enum class Representation { kSurface, kPoints, kWireframe };
enum class StandardView { kFront, kBack, kLeft, kRight, kTop, kBottom, kIsometric };

struct PickResult {
  int scan = -1;
  long point = -1;
  std::array<double, 3> position{};
};

class SceneView {
 public:
  SceneView();
  ~SceneView();
  SceneView(const SceneView&) = delete;
  SceneView& operator=(const SceneView&) = delete;

  /// Adds a scan and returns its id. The mesh is converted once; nothing refers to it afterwards.
  int AddScan(const geometry::TriangleMesh& mesh);
  /// Adds poly data made by ToPolyData (e.g. on a worker thread), optionally with its display
  /// colours already made by Colorize(poly, mode) there too.
  int AddScan(vtkSmartPointer<vtkPolyData> poly, vtkSmartPointer<vtkPolyData> colored = nullptr,
              ColorMode mode = ColorMode::kTexture);
  void RemoveScan(int id);
  void SetVisible(int id, bool visible);
  void SetColorMode(int id, ColorMode mode);
  ColorMode GetColorMode(int id) const;
  void SetSolidColor(int id, const std::array<unsigned char, 3>& rgb);
  void SetPointSize(double pixels);
  void SetLighting(bool on);
  void SetRepresentation(Representation r);
  Representation GetRepresentation() const { return representation_; }
  void SetShowAxes(bool on);
  void SetShowGrid(bool on);
  int ScanCount() const { return static_cast<int>(scans_.size()); }

  void ResetCamera();
  void SetStandardView(StandardView view);

  /// Axis-aligned bounds of the visible scans (xmin, xmax, ymin, ymax, zmin, zmax), or nullopt.
  std::optional<std::array<double, 6>> VisibleBounds() const;
  /// "bbox 400.0 x 320.0 x 30.0 mm" of the visible scans ("" when empty).
  std::string BoundsReadout() const;

  /// Nearest scan point to the ray under display pixel (x, y) (VTK display coordinates, origin at
  /// the bottom left) within `tolerance` of the viewport diagonal. Needs a render window size.
  PickResult Pick(int x, int y, double tolerance = 0.005);
  /// Two-point measurement: adds a point (marked); after two, shows the segment and returns its
  /// length. The distance text is drawn at the top left, clear of the corner axes.
  std::optional<double> AddMeasurePoint(const std::array<double, 3>& p);
  void ClearMeasurement();
  /// Marks a picked point with a small sphere (radius 0.6 % of the visible bounds' diagonal);
  /// ClearMeasurement() removes it too.
  void MarkPoint(const std::array<double, 3>& p);
  int MarkerCount() const { return static_cast<int>(markers_.size()); }
  /// The colour bar shown for depth / quality colouring (of the first visible scan so coloured):
  /// its title and range, or nullopt when no visible scan uses those modes.
  struct ColorBarInfo {
    std::string title;
    double lo = 0, hi = 1;
  };
  std::optional<ColorBarInfo> ColorBar() const;

  vtkRenderer* renderer() const;
  /// Attaches both renderers (scene + orientation axes corner) to a window.
  void AttachTo(vtkRenderWindow* window);
  /// Call before every render: keeps the corner axes aligned with the main camera.
  void SyncOverlays();

  /// Renders offscreen at a fixed size and returns the RGB image (CV_8UC3, top row first).
  /// Needs an OpenGL context (a display, e.g. Xvfb). Afterwards the scene goes back to the window
  /// it was attached to, or stays with the offscreen one (so Pick works at that size).
  cv::Mat RenderImage(int width, int height);

 private:
  struct Scan;
  void UpdateGrid();
  void UpdateColorBar();

  vtkRenderWindow* attached_ = nullptr;             ///< the window AttachTo gave (not owned)
  vtkSmartPointer<vtkRenderWindow> offscreen_;     ///< for RenderImage
  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkRenderer> axes_renderer_;
  vtkSmartPointer<vtkAxesActor> axes_;
  vtkSmartPointer<vtkCubeAxesActor> grid_;
  vtkSmartPointer<vtkActor> measure_line_;
  vtkSmartPointer<vtkTextActor> measure_text_;
  vtkSmartPointer<vtkScalarBarActor> color_bar_;
  std::vector<vtkSmartPointer<vtkActor>> markers_;
  std::map<int, std::unique_ptr<Scan>> scans_;
  std::vector<std::array<double, 3>> measure_points_;
  int next_id_ = 1;
  double point_size_ = 2.0;
  bool lighting_ = true;
  Representation representation_ = Representation::kSurface;
  bool show_grid_ = false;
};

}  // namespace fringe::viz

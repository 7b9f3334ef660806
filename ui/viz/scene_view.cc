#include "ui/viz/scene_view.h"

#include <opencv2/imgproc.hpp>
#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCubeAxesActor.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkLineSource.h>
#include <vtkLookupTable.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <vtkPointData.h>
#include <vtkPointPicker.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <cmath>
#include <cstdio>
#include <cstring>

namespace fringe::viz {

namespace {

void ApplyRepresentation(Representation r, vtkProperty* p) {
  switch (r) {
    case Representation::kSurface: p->SetRepresentationToSurface(); break;
    case Representation::kPoints: p->SetRepresentationToPoints(); break;
    case Representation::kWireframe: p->SetRepresentationToWireframe(); break;
  }
}

}  // namespace

struct SceneView::Scan {
  vtkSmartPointer<vtkPolyData> data;
  vtkSmartPointer<vtkPolyDataMapper> mapper;
  vtkSmartPointer<vtkActor> actor;
  ColorMode mode = ColorMode::kTexture;
  std::array<unsigned char, 3> solid{200, 200, 200};
  bool visible = true;
  bool is_cloud = false;
};

SceneView::SceneView() {
  renderer_ = vtkSmartPointer<vtkRenderer>::New();
  renderer_->SetBackground(0.16, 0.17, 0.19);
  renderer_->SetBackground2(0.32, 0.34, 0.38);
  renderer_->GradientBackgroundOn();
  axes_renderer_ = vtkSmartPointer<vtkRenderer>::New();
  axes_renderer_->SetViewport(0.0, 0.0, 0.16, 0.2);
  axes_renderer_->SetLayer(1);
  axes_renderer_->InteractiveOff();
  axes_ = vtkSmartPointer<vtkAxesActor>::New();
  axes_->SetTotalLength(1, 1, 1);
  axes_->SetShaftTypeToCylinder();
  axes_renderer_->AddActor(axes_);
  grid_ = vtkSmartPointer<vtkCubeAxesActor>::New();
  grid_->SetCamera(renderer_->GetActiveCamera());
  grid_->SetFlyModeToOuterEdges();
  grid_->DrawXGridlinesOn();
  grid_->DrawYGridlinesOn();
  grid_->DrawZGridlinesOn();
  grid_->SetXTitle("X mm");
  grid_->SetYTitle("Y mm");
  grid_->SetZTitle("Z mm");
  grid_->VisibilityOff();
  renderer_->AddActor(grid_);
  measure_text_ = vtkSmartPointer<vtkTextActor>::New();
  measure_text_->GetTextProperty()->SetFontSize(16);
  measure_text_->GetTextProperty()->SetColor(1.0, 0.9, 0.3);
  // Top left: the orientation axes own the bottom-left corner.
  measure_text_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  measure_text_->GetPositionCoordinate()->SetValue(0.02, 0.93);
  measure_text_->VisibilityOff();
  renderer_->AddActor2D(measure_text_);
  // Depth and quality colours get a bar on the right with the turbo map and its range.
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  lut->SetNumberOfTableValues(256);
  for (int i = 0; i < 256; ++i) {
    const auto& c = Turbo()[i];
    lut->SetTableValue(i, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0, 1.0);
  }
  lut->Build();
  color_bar_ = vtkSmartPointer<vtkScalarBarActor>::New();
  color_bar_->SetLookupTable(lut);
  color_bar_->SetNumberOfLabels(5);
  color_bar_->SetBarRatio(0.25);
  color_bar_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  color_bar_->GetPositionCoordinate()->SetValue(0.9, 0.08);
  color_bar_->SetWidth(0.09);
  color_bar_->SetHeight(0.78);
  color_bar_->GetLabelTextProperty()->SetFontSize(12);
  color_bar_->GetTitleTextProperty()->SetFontSize(12);
  color_bar_->UnconstrainedFontSizeOn();
  color_bar_->SetVerticalTitleSeparation(8);
  color_bar_->SetLabelFormat("%.1f");
  color_bar_->VisibilityOff();
  renderer_->AddActor2D(color_bar_);
  // Fewer, larger-spaced grid labels: minor ticks off (they crowded the labels).
  grid_->XAxisMinorTickVisibilityOff();
  grid_->YAxisMinorTickVisibilityOff();
  grid_->ZAxisMinorTickVisibilityOff();
  SetStandardView(StandardView::kFront);
}

SceneView::~SceneView() = default;

vtkRenderer* SceneView::renderer() const { return renderer_; }

int SceneView::AddScan(const geometry::TriangleMesh& mesh) { return AddScan(ToPolyData(mesh)); }

int SceneView::AddScan(vtkSmartPointer<vtkPolyData> poly, vtkSmartPointer<vtkPolyData> colored,
                       ColorMode mode) {
  auto scan = std::make_unique<Scan>();
  scan->data = poly;
  scan->is_cloud = poly->GetNumberOfPolys() == 0;
  scan->mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  scan->mapper->SetScalarModeToUsePointData();
  scan->mapper->SetColorModeToDirectScalars();
  scan->actor = vtkSmartPointer<vtkActor>::New();
  scan->actor->SetMapper(scan->mapper);
  scan->mode = mode;
  if (mode == ColorMode::kTexture && !scan->data->GetPointData()->GetArray("rgb")) scan->mode = ColorMode::kDepth;
  scan->mapper->SetInputData(colored && scan->mode == mode ? colored : Colorize(scan->data, scan->mode, scan->solid));
  scan->actor->GetProperty()->SetPointSize(point_size_);
  scan->actor->GetProperty()->SetLighting(lighting_ && !scan->is_cloud);
  ApplyRepresentation(representation_, scan->actor->GetProperty());
  renderer_->AddActor(scan->actor);
  const int id = next_id_++;
  scans_[id] = std::move(scan);
  UpdateGrid();
  UpdateColorBar();
  return id;
}

void SceneView::RemoveScan(int id) {
  auto it = scans_.find(id);
  if (it == scans_.end()) return;
  renderer_->RemoveActor(it->second->actor);
  scans_.erase(it);
  UpdateGrid();
  UpdateColorBar();
}

void SceneView::SetVisible(int id, bool visible) {
  auto it = scans_.find(id);
  if (it == scans_.end()) return;
  it->second->visible = visible;
  it->second->actor->SetVisibility(visible);
  UpdateGrid();
  UpdateColorBar();
}

void SceneView::SetColorMode(int id, ColorMode mode) {
  auto it = scans_.find(id);
  if (it == scans_.end()) return;
  it->second->mode = mode;
  it->second->mapper->SetInputData(Colorize(it->second->data, mode, it->second->solid));
  UpdateColorBar();
}

ColorMode SceneView::GetColorMode(int id) const {
  auto it = scans_.find(id);
  return it == scans_.end() ? ColorMode::kSolid : it->second->mode;
}

void SceneView::SetSolidColor(int id, const std::array<unsigned char, 3>& rgb) {
  auto it = scans_.find(id);
  if (it == scans_.end()) return;
  it->second->solid = rgb;
  it->second->mapper->SetInputData(Colorize(it->second->data, it->second->mode, rgb));
}

void SceneView::SetPointSize(double px) {
  point_size_ = px;
  for (auto& [id, s] : scans_) s->actor->GetProperty()->SetPointSize(px);
}

void SceneView::SetLighting(bool on) {
  lighting_ = on;
  for (auto& [id, s] : scans_) s->actor->GetProperty()->SetLighting(on && !s->is_cloud);
}

void SceneView::SetRepresentation(Representation r) {
  representation_ = r;
  for (auto& [id, s] : scans_) ApplyRepresentation(r, s->actor->GetProperty());
}

void SceneView::SetShowAxes(bool on) { axes_->SetVisibility(on); }

void SceneView::SetShowGrid(bool on) {
  show_grid_ = on;
  UpdateGrid();
}

std::optional<std::array<double, 6>> SceneView::VisibleBounds() const {
  std::array<double, 6> b{1e300, -1e300, 1e300, -1e300, 1e300, -1e300};
  bool any = false;
  for (const auto& [id, s] : scans_) {
    if (!s->visible || s->data->GetNumberOfPoints() == 0) continue;
    double sb[6];
    s->data->GetBounds(sb);
    for (int k = 0; k < 3; ++k) {
      b[2 * k] = std::min(b[2 * k], sb[2 * k]);
      b[2 * k + 1] = std::max(b[2 * k + 1], sb[2 * k + 1]);
    }
    any = true;
  }
  if (!any) return std::nullopt;
  return b;
}

std::string SceneView::BoundsReadout() const {
  const auto b = VisibleBounds();
  if (!b) return "";
  char buf[96];
  std::snprintf(buf, sizeof(buf), "bbox %.1f x %.1f x %.1f mm", (*b)[1] - (*b)[0], (*b)[3] - (*b)[2],
                (*b)[5] - (*b)[4]);
  return buf;
}

std::optional<SceneView::ColorBarInfo> SceneView::ColorBar() const {
  for (const auto& [id, scan] : scans_) {
    if (!scan->visible) continue;
    if (scan->mode == ColorMode::kDepth) {
      double b[6];
      scan->data->GetBounds(b);
      return ColorBarInfo{"Z mm", b[4], b[5] > b[4] ? b[5] : b[4] + 1};  // as Colorize spans it
    }
    if (scan->mode == ColorMode::kQuality && scan->data->GetPointData()->GetArray("quality"))
      return ColorBarInfo{"quality", 0, 1};
  }
  return std::nullopt;
}

void SceneView::UpdateColorBar() {
  const auto bar = ColorBar();
  if (!bar) {
    color_bar_->VisibilityOff();
    return;
  }
  auto* lut = vtkLookupTable::SafeDownCast(color_bar_->GetLookupTable());
  // Depth runs red (near) to blue (far): the table reversed, as Colorize maps it.
  lut->SetRange(bar->lo, bar->hi);
  const bool depth = bar->title == "Z mm";
  for (int i = 0; i < 256; ++i) {
    const auto& c = Turbo()[depth ? 255 - i : i];
    lut->SetTableValue(i, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0, 1.0);
  }
  lut->Modified();
  color_bar_->SetTitle(bar->title.c_str());
  color_bar_->SetLabelFormat(depth ? "%.1f" : "%.2f");
  color_bar_->VisibilityOn();
}

void SceneView::UpdateGrid() {
  const auto b = VisibleBounds();
  if (!b || !show_grid_) {
    grid_->VisibilityOff();
    return;
  }
  double bb[6];
  std::copy(b->begin(), b->end(), bb);
  grid_->SetBounds(bb);
  grid_->VisibilityOn();
}

void SceneView::ResetCamera() {
  const auto b = VisibleBounds();
  if (b) {
    double bb[6];
    std::copy(b->begin(), b->end(), bb);
    renderer_->ResetCamera(bb);
  } else {
    renderer_->ResetCamera();
  }
}

void SceneView::SetStandardView(StandardView view) {
  vtkCamera* cam = renderer_->GetActiveCamera();
  // Scans live in the scanner camera's frame: X right, Y down, Z forward.
  double dir[3] = {0, 0, 1}, up[3] = {0, -1, 0};
  switch (view) {
    case StandardView::kFront: break;  // as the scanner saw it
    case StandardView::kBack: dir[2] = -1; break;
    case StandardView::kLeft: dir[0] = 1; dir[2] = 0; break;
    case StandardView::kRight: dir[0] = -1; dir[2] = 0; break;
    case StandardView::kTop: dir[1] = 1; dir[2] = 0; up[1] = 0; up[2] = 1; break;
    case StandardView::kBottom: dir[1] = -1; dir[2] = 0; up[1] = 0; up[2] = -1; break;
    case StandardView::kIsometric: dir[0] = 0.5; dir[1] = 0.5; dir[2] = 0.707; break;
  }
  cam->SetFocalPoint(0, 0, 0);
  cam->SetPosition(-dir[0], -dir[1], -dir[2]);
  cam->SetViewUp(up);
  ResetCamera();
}

PickResult SceneView::Pick(int x, int y, double tolerance) {
  PickResult r;
  vtkNew<vtkPointPicker> picker;
  picker->SetTolerance(tolerance);
  if (!picker->Pick(x, y, 0, renderer_)) return r;
  vtkActor* actor = picker->GetActor();
  for (const auto& [id, s] : scans_) {
    if (s->actor.GetPointer() == actor) r.scan = id;
  }
  if (r.scan < 0 || picker->GetPointId() < 0) return r;
  r.point = picker->GetPointId();
  double p[3];
  scans_[r.scan]->data->GetPoint(r.point, p);
  r.position = {p[0], p[1], p[2]};
  return r;
}

void SceneView::MarkPoint(const std::array<double, 3>& p) {
  double radius = 1.0;
  if (const auto b = VisibleBounds())
    radius = std::max(1e-3, 0.006 * std::sqrt(std::pow((*b)[1] - (*b)[0], 2) + std::pow((*b)[3] - (*b)[2], 2) +
                                              std::pow((*b)[5] - (*b)[4], 2)));
  vtkNew<vtkSphereSource> sphere;
  sphere->SetCenter(p.data());
  sphere->SetRadius(radius);
  sphere->SetThetaResolution(16);
  sphere->SetPhiResolution(12);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(sphere->GetOutputPort());
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(1.0, 0.9, 0.3);
  renderer_->AddActor(actor);
  markers_.push_back(actor);
}

std::optional<double> SceneView::AddMeasurePoint(const std::array<double, 3>& p) {
  if (measure_points_.size() >= 2) ClearMeasurement();
  measure_points_.push_back(p);
  MarkPoint(p);
  if (measure_points_.size() < 2) return std::nullopt;
  const auto& a = measure_points_[0];
  const auto& b = measure_points_[1];
  const double d = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                             (a[2] - b[2]) * (a[2] - b[2]));
  vtkNew<vtkLineSource> line;
  line->SetPoint1(a.data());
  line->SetPoint2(b.data());
  line->Update();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(line->GetOutput());
  measure_line_ = vtkSmartPointer<vtkActor>::New();
  measure_line_->SetMapper(mapper);
  measure_line_->GetProperty()->SetColor(1.0, 0.9, 0.3);
  measure_line_->GetProperty()->SetLineWidth(3);
  renderer_->AddActor(measure_line_);
  char buf[64];
  std::snprintf(buf, sizeof(buf), "distance %.3f mm", d);
  measure_text_->SetInput(buf);
  measure_text_->VisibilityOn();
  return d;
}

void SceneView::ClearMeasurement() {
  measure_points_.clear();
  for (auto& m : markers_) renderer_->RemoveActor(m);
  markers_.clear();
  if (measure_line_) renderer_->RemoveActor(measure_line_);
  measure_line_ = nullptr;
  measure_text_->VisibilityOff();
}

void SceneView::AttachTo(vtkRenderWindow* window) {
  if (window != offscreen_.GetPointer()) attached_ = window;
  window->SetNumberOfLayers(2);
  window->AddRenderer(renderer_);
  window->AddRenderer(axes_renderer_);
}

void SceneView::SyncOverlays() {
  vtkCamera* main = renderer_->GetActiveCamera();
  vtkCamera* corner = axes_renderer_->GetActiveCamera();
  double dop[3];
  main->GetDirectionOfProjection(dop);
  corner->SetFocalPoint(0, 0, 0);
  corner->SetPosition(-4 * dop[0], -4 * dop[1], -4 * dop[2]);
  corner->SetViewUp(main->GetViewUp());
  axes_renderer_->ResetCameraClippingRange();
  // An axis seen end-on (e.g. Z in the front view) would pile all its labels into one corner.
  grid_->SetXAxisVisibility(std::abs(dop[0]) < 0.95);
  grid_->SetYAxisVisibility(std::abs(dop[1]) < 0.95);
  grid_->SetZAxisVisibility(std::abs(dop[2]) < 0.95);
}

cv::Mat SceneView::RenderImage(int width, int height) {
  if (!offscreen_) {
    offscreen_ = vtkSmartPointer<vtkRenderWindow>::New();
    offscreen_->SetOffScreenRendering(1);
    offscreen_->SetMultiSamples(0);
  }
  vtkRenderWindow* window = offscreen_;
  window->SetSize(width, height);
  if (attached_) {
    attached_->RemoveRenderer(renderer_);
    attached_->RemoveRenderer(axes_renderer_);
  }
  AttachTo(window);
  SyncOverlays();
  renderer_->ResetCameraClippingRange();
  window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkImageData* img = grab->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  cv::Mat rgb(dims[1], dims[0], CV_8UC3);
  const auto* src = static_cast<const unsigned char*>(img->GetScalarPointer());
  for (int y = 0; y < dims[1]; ++y)  // VTK's first row is the bottom one
    std::memcpy(rgb.ptr(dims[1] - 1 - y), src + static_cast<size_t>(y) * dims[0] * 3, static_cast<size_t>(dims[0]) * 3);
  if (attached_) {
    window->RemoveRenderer(renderer_);
    window->RemoveRenderer(axes_renderer_);
    AttachTo(attached_);
  }
  return rgb;
}

}  // namespace fringe::viz

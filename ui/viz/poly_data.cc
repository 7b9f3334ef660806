#include "ui/viz/poly_data.h"

#include <opencv2/imgproc.hpp>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnsignedCharArray.h>

#include <cmath>
#include <cstring>
#include <algorithm>
#include <limits>
#include <vector>

namespace fringe::viz {

const char* ColorModeName(ColorMode m) {
  switch (m) {
    case ColorMode::kTexture: return "texture";
    case ColorMode::kDepth: return "depth";
    case ColorMode::kQuality: return "quality";
    case ColorMode::kNormal: return "normal";
    case ColorMode::kSolid: return "solid";
  }
  return "?";
}

// Turbo colour map as 256 RGB entries (OpenCV's table).
const std::array<std::array<unsigned char, 3>, 256>& Turbo() {
  static const auto table = [] {
    std::array<std::array<unsigned char, 3>, 256> t{};
    cv::Mat ramp(1, 256, CV_8U);
    for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(i) = static_cast<uint8_t>(i);
    cv::Mat bgr;
    cv::applyColorMap(ramp, bgr, cv::COLORMAP_TURBO);
    for (int i = 0; i < 256; ++i) {
      const cv::Vec3b c = bgr.at<cv::Vec3b>(i);
      t[i] = {c[2], c[1], c[0]};
    }
    return t;
  }();
  return table;
}

vtkSmartPointer<vtkPolyData> ToPolyData(const geometry::TriangleMesh& mesh) {
  const auto& v = mesh.vertices;
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToFloat();
  // Without faces keep only the valid points, remembering which source vertex each one is.
  std::vector<long> source;
  if (mesh.faces.empty()) {
    for (size_t i = 0; i < v.points.size(); ++i)
      if (geometry::PointCloud::IsValid(v.points[i])) source.push_back(static_cast<long>(i));
  } else {
    source.resize(v.points.size());
    for (size_t i = 0; i < source.size(); ++i) source[i] = static_cast<long>(i);
  }
  const vtkIdType n = static_cast<vtkIdType>(source.size());
  points->SetNumberOfPoints(n);
  float* pts = static_cast<float*>(points->GetVoidPointer(0));
  for (vtkIdType i = 0; i < n; ++i) {
    const auto& p = v.points[source[i]];
    pts[3 * i] = p.x();
    pts[3 * i + 1] = p.y();
    pts[3 * i + 2] = p.z();
  }
  poly->SetPoints(points);

  auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
  auto conn = vtkSmartPointer<vtkIdTypeArray>::New();
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  if (mesh.faces.empty()) {
    offsets->SetNumberOfValues(n + 1);
    conn->SetNumberOfValues(n);
    for (vtkIdType i = 0; i < n; ++i) {
      offsets->SetValue(i, i);
      conn->SetValue(i, i);
    }
    offsets->SetValue(n, n);
    cells->SetData(offsets, conn);
    poly->SetVerts(cells);
  } else {
    const vtkIdType f = static_cast<vtkIdType>(mesh.faces.size());
    offsets->SetNumberOfValues(f + 1);
    conn->SetNumberOfValues(3 * f);
    for (vtkIdType i = 0; i < f; ++i) {
      offsets->SetValue(i, 3 * i);
      for (int k = 0; k < 3; ++k) conn->SetValue(3 * i + k, mesh.faces[i][k]);
    }
    offsets->SetValue(f, 3 * f);
    cells->SetData(offsets, conn);
    poly->SetPolys(cells);
  }
  if (v.colors.size() == v.points.size() && !v.colors.empty()) {
    auto rgb = vtkSmartPointer<vtkUnsignedCharArray>::New();
    rgb->SetName("rgb");
    rgb->SetNumberOfComponents(3);
    rgb->SetNumberOfTuples(n);
    for (vtkIdType i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) rgb->SetValue(3 * i + k, v.colors[source[i]][k]);
    poly->GetPointData()->AddArray(rgb);
  }
  if (v.quality.size() == v.points.size() && !v.quality.empty()) {
    auto q = vtkSmartPointer<vtkFloatArray>::New();
    q->SetName("quality");
    q->SetNumberOfValues(n);
    for (vtkIdType i = 0; i < n; ++i) q->SetValue(i, v.quality[source[i]]);
    poly->GetPointData()->AddArray(q);
  }
  if (v.normals.size() == v.points.size() && !v.normals.empty()) {
    auto nn = vtkSmartPointer<vtkFloatArray>::New();
    nn->SetName("normals");
    nn->SetNumberOfComponents(3);
    nn->SetNumberOfTuples(n);
    for (vtkIdType i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) nn->SetValue(3 * i + k, v.normals[source[i]][k]);
    poly->GetPointData()->SetNormals(nn);
  }
  return poly;
}

vtkSmartPointer<vtkPolyData> Colorize(vtkPolyData* data, ColorMode mode,
                                      const std::array<unsigned char, 3>& solid) {
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->ShallowCopy(data);
  const vtkIdType n = data->GetNumberOfPoints();
  auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colors->SetName("display");
  colors->SetNumberOfComponents(3);
  colors->SetNumberOfTuples(n);
  auto* rgb = vtkUnsignedCharArray::SafeDownCast(data->GetPointData()->GetArray("rgb"));
  auto* quality = vtkFloatArray::SafeDownCast(data->GetPointData()->GetArray("quality"));
  auto* normals = data->GetPointData()->GetNormals();
  if ((mode == ColorMode::kTexture && !rgb) || (mode == ColorMode::kQuality && !quality) ||
      (mode == ColorMode::kNormal && !normals))
    mode = ColorMode::kSolid;  // the data lacks the attribute
  double lo = 0, hi = 1;
  if (mode == ColorMode::kDepth) {
    double b[6];
    data->GetBounds(b);
    lo = b[4];
    hi = b[5] > b[4] ? b[5] : b[4] + 1;
  }
  const auto& turbo = Turbo();
  for (vtkIdType i = 0; i < n; ++i) {
    std::array<unsigned char, 3> c = solid;
    switch (mode) {
      case ColorMode::kTexture:
        for (int k = 0; k < 3; ++k) c[k] = rgb->GetValue(3 * i + k);
        break;
      case ColorMode::kDepth: {
        double p[3];
        data->GetPoint(i, p);
        // Near is red, far is blue (turbo reversed), as depth maps usually read.
        const int idx = static_cast<int>(std::lround(255.0 * (1.0 - (p[2] - lo) / (hi - lo))));
        c = turbo[std::clamp(idx, 0, 255)];
        break;
      }
      case ColorMode::kQuality:
        c = turbo[std::clamp(static_cast<int>(std::lround(255.0 * quality->GetValue(i))), 0, 255)];
        break;
      case ColorMode::kNormal: {
        double nn[3];
        normals->GetTuple(i, nn);
        for (int k = 0; k < 3; ++k) c[k] = static_cast<unsigned char>(std::clamp(127.5 * (nn[k] + 1.0), 0.0, 255.0));
        break;
      }
      case ColorMode::kSolid: break;
    }
    for (int k = 0; k < 3; ++k) colors->SetValue(3 * i + k, c[k]);
  }
  out->GetPointData()->SetScalars(colors);
  return out;
}

}  // namespace fringe::viz

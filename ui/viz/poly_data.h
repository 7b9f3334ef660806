#pragma once
// Meshes as VTK poly data and their display colours, without Qt: what SceneView draws, made
// on the GUI thread or on a worker (the studio converts large scans off the GUI thread).
//
//   auto poly = viz::ToPolyData(mesh);
//   auto shown = viz::Colorize(poly, viz::ColorMode::kDepth);

#include <vtkSmartPointer.h>

#include <array>

#include "core/geometry/point_cloud.h"

class vtkPolyData;

namespace fringe::viz {

enum class ColorMode { kTexture, kDepth, kQuality, kNormal, kSolid };

const char* ColorModeName(ColorMode m);

/// VTK poly data of a mesh (triangles) or, without faces, of its valid points (vertices).
/// Point data arrays: "rgb" (texture colours, if any), "quality", "normals".
vtkSmartPointer<vtkPolyData> ToPolyData(const geometry::TriangleMesh& mesh);

/// RGB colours per point for a colour mode (depth and quality use the turbo colour map over
/// [lo, hi]; lo = hi = 0 picks the data range).
vtkSmartPointer<vtkPolyData> Colorize(vtkPolyData* data, ColorMode mode,
                                      const std::array<unsigned char, 3>& solid = {200, 200, 200});

/// The turbo colour map as 256 RGB entries (OpenCV's table): depth and quality colours, and
/// SceneView's colour bar.
const std::array<std::array<unsigned char, 3>, 256>& Turbo();

}  // namespace fringe::viz

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <unistd.h>

#include "core/mesh/filters.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/organized_mesh.h"

namespace fringe::mesh {
namespace {
namespace fs = std::filesystem;
using geometry::PointCloud;
using geometry::TriangleMesh;

class MeshIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fringe_mesh_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string P(const std::string& n) const { return (dir_ / n).string(); }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(P(name), std::ios::binary) << text;
    return P(name);
  }
  fs::path dir_;
};

TriangleMesh SampleMesh() {
  TriangleMesh m;
  auto& v = m.vertices;
  for (int i = 0; i < 5; ++i) {
    v.points.emplace_back(i * 1.5f, -i * 0.25f, 500.0f + i);
    v.normals.emplace_back(0.f, 0.6f, -0.8f);
    v.colors.push_back({static_cast<uint8_t>(10 * i), 200, static_cast<uint8_t>(255 - i)});
    v.quality.push_back(0.1f * i);
  }
  v.width = 5;
  v.height = 1;
  m.faces = {{0, 1, 2}, {2, 3, 4}};
  return m;
}

void ExpectSame(const TriangleMesh& a, const TriangleMesh& b, bool quality) {
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.faces, b.faces);
  for (size_t i = 0; i < a.vertices.size(); ++i) {
    EXPECT_NEAR((a.vertices.points[i] - b.vertices.points[i]).norm(), 0, 1e-4);
    EXPECT_NEAR((a.vertices.normals[i] - b.vertices.normals[i]).norm(), 0, 1e-4);
    EXPECT_EQ(a.vertices.colors[i], b.vertices.colors[i]);
    if (quality) {
      EXPECT_NEAR(a.vertices.quality[i], b.vertices.quality[i], 1e-6);
    }
  }
}

TEST_F(MeshIoTest, PlyBinaryAndAsciiRoundTrip) {
  const TriangleMesh m = SampleMesh();
  for (bool binary : {true, false}) {
    WriteOptions o;
    o.binary = binary;
    const std::string p = P(binary ? "b.ply" : "a.ply");
    ASSERT_TRUE(WriteMesh(p, m, o).ok());
    auto back = ReadMesh(p);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    ExpectSame(m, *back, true);
  }
}

TEST_F(MeshIoTest, PlyCarriesProjectorCoordinatesAndItsDeclaredUnit) {
  TriangleMesh m = SampleMesh();
  for (int i = 0; i < 5; ++i) m.vertices.projector.emplace_back(100.25f + i, i == 2 ? NAN : 300.5f - i);
  for (bool binary : {true, false}) {
    WriteOptions o;
    o.binary = binary;
    const std::string p = P(binary ? "pb.ply" : "pa.ply");
    ASSERT_TRUE(WriteMesh(p, m, o).ok());
    auto back = ReadMesh(p);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(back->units, "mm");  // the writer says so
    ASSERT_EQ(back->vertices.projector.size(), 5u);
    for (int i = 0; i < 5; ++i) {
      EXPECT_FLOAT_EQ(back->vertices.projector[i].x(), 100.25f + i);
      if (i == 2) EXPECT_TRUE(std::isnan(back->vertices.projector[i].y()));
      else EXPECT_FLOAT_EQ(back->vertices.projector[i].y(), 300.5f - i);
    }
  }
  const std::string body = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n";
  const std::pair<const char*, const char*> units[] = {{"comment units: m", "m"}, {"comment unit meters", "m"},
                                                       {"comment scanned in cm (units = cm)", "cm"},
                                                       {"comment Units: Inches", "in"}, {"comment some scanner", ""}};
  for (const auto& [comment, unit] : units) {
    auto r = ReadMesh(Write("u.ply", std::string("ply\nformat ascii 1.0\n") + comment + "\n" + body));
    ASSERT_TRUE(r.ok()) << comment;
    EXPECT_EQ(r->units, unit) << comment;
  }
}

TEST_F(MeshIoTest, ObjRoundTripAndOptionsDropAttributes) {
  const TriangleMesh m = SampleMesh();
  ASSERT_TRUE(WriteMesh(P("m.obj"), m).ok());
  auto back = ReadMesh(P("m.obj"));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSame(m, *back, false);
  WriteOptions bare;
  bare.colors = bare.normals = bare.quality = false;
  ASSERT_TRUE(WriteMesh(P("bare.ply"), m, bare).ok());
  auto b = ReadMesh(P("bare.ply"));
  ASSERT_TRUE(b.ok());
  EXPECT_TRUE(b->vertices.colors.empty());
  EXPECT_TRUE(b->vertices.normals.empty());
  EXPECT_EQ(b->faces.size(), 2u);
}

// OBJ with its texture: vt from the camera projection, the .mtl naming the .png, and faces
// referencing UVs only where all three corners have one.
TEST_F(MeshIoTest, TexturedObjCarriesUvsMaterialAndImage) {
  TriangleMesh m = SampleMesh();
  geometry::PinholeCamera cam;
  cam.width = 64;
  cam.height = 48;
  cam.fx = cam.fy = 100;
  cam.cx = 31.5;
  cam.cy = 23.5;
  m.vertices.points[4] = Eigen::Vector3f(400, 0, 500);  // outside the image: no UV
  Texture t;
  t.image = cv::Mat(48, 64, CV_8U, cv::Scalar(128));
  t.uv = CameraUvs(m, cam);
  // Vertex 0 projects to the principal point: the image centre.
  EXPECT_NEAR(t.uv[0].x(), 0.5, 1e-6);
  EXPECT_NEAR(t.uv[0].y(), 0.5, 1e-6);
  EXPECT_FALSE(std::isfinite(t.uv[4].x()));
  ASSERT_TRUE(WriteTexturedObj(P("scan.obj"), m, t).ok());
  EXPECT_TRUE(fs::exists(P("scan.png")));
  std::ifstream mtl(P("scan.mtl"));
  const std::string mtl_text((std::istreambuf_iterator<char>(mtl)), {});
  EXPECT_NE(mtl_text.find("map_Kd scan.png"), std::string::npos);
  std::ifstream obj(P("scan.obj"));
  std::string line;
  int vt = 0;
  std::vector<std::string> faces;
  while (std::getline(obj, line)) {
    if (line.rfind("vt ", 0) == 0) ++vt;
    if (line.rfind("f ", 0) == 0) faces.push_back(line);
  }
  EXPECT_EQ(vt, 5);
  ASSERT_EQ(faces.size(), 2u);
  EXPECT_EQ(faces[0], "f 1/1/1 2/2/2 3/3/3");
  EXPECT_EQ(faces[1], "f 3//3 4//4 5//5");  // vertex 5 has no UV
  auto back = ReadMesh(P("scan.obj"));  // still a mesh any reader takes
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->faces.size(), 2u);
  t.uv.pop_back();
  EXPECT_EQ(WriteTexturedObj(P("bad.obj"), m, t).code(), base::StatusCode::kInvalidArgument);
  EXPECT_FALSE(fs::exists(P("bad.obj")));
}

TEST_F(MeshIoTest, PointCloudsSkipInvalidPoints) {
  PointCloud c;
  c.width = 2;
  c.height = 2;
  c.points = {{0, 0, 1}, Eigen::Vector3f::Constant(NAN), {1, 0, 1}, {1, 1, 1}};
  ASSERT_TRUE(WritePointCloud(P("c.ply"), c).ok());
  EXPECT_EQ(ReadMesh(P("c.ply"))->vertices.size(), 3u);
}

TEST_F(MeshIoTest, MalformedFilesGetClearMessages) {
  ASSERT_TRUE(WriteMesh(P("good.ply"), SampleMesh()).ok());
  std::ifstream in(P("good.ply"), std::ios::binary);
  std::string good((std::istreambuf_iterator<char>(in)), {});
  struct Case {
    std::string name, text, expect;
  } cases[] = {
      {"magic.ply", "plx\nformat ascii 1.0\nend_header\n", "not a PLY file"},
      {"noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n", "end_header"},
      {"truncated.ply", good.substr(0, good.size() - 20), "truncated"},
      {"huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                   "property float y\nproperty float z\nend_header\n", "too short"},
      // Counts from an ASCII header are as untrusted as binary ones: 110 M vertices claimed by a
      // file of two, refused before anything is allocated for them.
      {"hugeascii.ply", "ply\nformat ascii 1.0\nelement vertex 110000000\nproperty float x\nproperty float y\n"
                        "property float z\nend_header\n0 0 0\n1 1 1\n" + std::string(4000, ' '),
       "declares 110000000 entries but the rest of the file holds at most"},
      {"noxyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float q\nend_header\n1\n", "lacks x"},
      {"badface.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                      "0 0 0\n3 0 0 7\n", "face 0 refers to vertex 7"},
      {"text.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                   "property float z\nend_header\n1 two 3\n", "malformed value for 'y'"},
      {"badtype.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", "unknown property type"},
      {"bad.obj", "v 1 2 3\nv 1 2\n", "line 2: vertex needs 3 numbers"},
      {"badidx.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "line 4: face refers to vertex 9"},
      {"weird.obj", "v 0 0 0\nbanana 1\n", "unknown statement 'banana'"},
      // Found by the fuzzers (tests/fuzz): values no int or float can hold.
      {"bigindex.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                       "property float z\nelement face 1\nproperty list uchar double vertex_indices\nend_header\n"
                       "0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5e9\n", "refers to vertex -1"},
      {"bigvalue.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
                       "property double z\nend_header\n0 1e300 0\n", "beyond single precision"},
      {"bigvalue.obj", "v 0 1e300 0\n", "line 1: vertex coordinate"},
      {"emptyelement.ply", "ply\nformat binary_little_endian 1.0\nelement nothing 488888888888888888\n"
                           "element vertex 1\nproperty float x\nproperty float y\nend_header\n", "declares 1 entries but the file is too short"},
      {"twovertex.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                        "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
                        "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
                        "0 0 0 0 0 1\n1 1 1\n", "more than one 'vertex' element"},
  };
  for (const auto& c : cases) {
    auto r = ReadMesh(Write(c.name, c.text));
    ASSERT_FALSE(r.ok()) << c.name;
    EXPECT_NE(r.status().message().find(c.name), std::string::npos) << r.status().message();
    EXPECT_NE(r.status().message().find(c.expect), std::string::npos) << c.name << ": " << r.status().message();
  }
  EXPECT_FALSE(ReadMesh(P("absent.ply")).ok());
  EXPECT_FALSE(WriteMesh(P("x.stl"), SampleMesh()).ok());
  EXPECT_FALSE(fs::exists(P("x.stl")));
}

PointCloud Grid(int w, int h, const std::function<float(int, int)>& z) {
  PointCloud c;
  c.width = w;
  c.height = h;
  const float f = 1000.f;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float d = z(x, y);
      c.points.emplace_back((x - w / 2.f) / f * d, (y - h / 2.f) / f * d, d);
    }
  return c;
}

TEST(OrganizedMesh, FullGridAndNoFacesAcrossAStep) {
  OrganizedMeshOptions o;
  o.focal_px = 1000;
  TriangleMesh m;
  const PointCloud flat = Grid(40, 30, [](int, int) { return 500.f; });
  ASSERT_TRUE(MeshOrganized(flat, o, &m).ok());
  EXPECT_EQ(m.faces.size(), 2u * 39 * 29);
  // Faces face the camera (normal towards -Z).
  const auto& f = m.faces[0];
  const auto& p = m.vertices.points;
  EXPECT_LT((p[f[1]] - p[f[0]]).cross(p[f[2]] - p[f[0]]).z(), 0);

  const PointCloud step = Grid(40, 30, [](int x, int) { return x < 20 ? 500.f : 480.f; });
  ASSERT_TRUE(MeshOrganized(step, o, &m).ok());
  EXPECT_EQ(m.faces.size(), 2u * 38 * 29);  // the column of cells spanning the step is cut
  for (const auto& face : m.faces) {
    const float z0 = m.vertices.points[face[0]].z();
    for (int v : face) EXPECT_EQ(m.vertices.points[v].z(), z0);
  }
  PointCloud holes = flat;
  holes.points[5 * 40 + 5] = Eigen::Vector3f::Constant(NAN);
  ASSERT_TRUE(MeshOrganized(holes, o, &m).ok());
  EXPECT_EQ(m.faces.size(), 2u * 39 * 29 - 4);  // each of the 4 cells around a missing vertex keeps one triangle
}

// A cloud that lost its grid (a PLY export, shuffled) meshed again on its camera: every pixel's
// point back in place gives the full grid of faces; the cloud of another rig is refused.
TEST(OrganizedMesh, RemeshOnCameraRestoresTheGrid) {
  geometry::PinholeCamera cam;
  cam.width = 40, cam.height = 30, cam.fx = cam.fy = 100, cam.cx = 19.5, cam.cy = 14.5;
  PointCloud cloud;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      cloud.points.emplace_back((x - cam.cx) * 5.0f, (y - cam.cy) * 5.0f, 500.f);  // z = 500: pixel (x, y)
  std::mt19937 rng(3);
  std::shuffle(cloud.points.begin(), cloud.points.end(), rng);
  cloud.width = static_cast<int>(cloud.points.size());
  cloud.height = 1;
  TriangleMesh m;
  size_t removed = 7;
  ASSERT_TRUE(RemeshOnCamera(cloud, cam, false, {}, &m, &removed).ok());
  EXPECT_EQ(m.faces.size(), 2u * 39 * 29);
  EXPECT_EQ(removed, 0u);
  PointCloud behind = cloud;
  for (auto& p : behind.points) p.z() = -500;
  const base::Status s = RemeshOnCamera(behind, cam, false, {}, &m, &removed);
  EXPECT_EQ(s.code(), base::StatusCode::kBadInput);
  EXPECT_NE(s.message().find("no point projects into the 40x30 camera"), std::string::npos) << s.ToString();
}

TEST(OutlierFilter, OrganizedAndPclRemoveInjectedOutliers) {
  std::mt19937 rng(11);
  std::normal_distribution<float> n(0, 0.05f);
  PointCloud c = Grid(120, 100, [&](int, int) { return 500.f + n(rng); });
  const std::vector<size_t> bad = {1234, 5000, 9001};
  for (size_t i : bad) c.points[i].z() += 25.f;
  PointCloud organized = c;
  size_t removed = 0;
  ASSERT_TRUE(RemoveStatisticalOutliers({}, &organized, &removed).ok());
  for (size_t i : bad) EXPECT_FALSE(PointCloud::IsValid(organized.points[i]));
  EXPECT_LT(removed, 40u);  // the outliers plus a few of their neighbours, < 0.4 % of 12000
  EXPECT_TRUE(organized.organized());

  PointCloud loose = c.Compacted();  // unorganized: PCL's k-d tree path
  ASSERT_TRUE(RemoveStatisticalOutliers({}, &loose, &removed).ok());
  EXPECT_GE(removed, bad.size());
  EXPECT_LT(removed, 40u);
  for (const auto& p : loose.points) EXPECT_LT(p.z(), 510.f);
  OutlierFilterOptions wrong;
  wrong.neighbours = 0;
  EXPECT_EQ(RemoveStatisticalOutliers(wrong, &loose).code(), base::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fringe::mesh

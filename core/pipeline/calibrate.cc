#include "core/pipeline/calibrate.h"

#include "core/pipeline/calibration_views.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/base/atomic_file.h"
#include "core/geometry/omni_io.h"
#include "core/devices/folder_camera.h"
#include "core/pipeline/scan.h"

namespace fringe::pipeline {
namespace {

using base::Status;


std::string Now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M", std::localtime(&t));
  return buf;
}

void WriteStd(cv::FileStorage& fs, const std::string& node, const calib::CameraCalibration& c) {
  fs << node << "{";
  fs << "model" << calib::DistortionModelName(c.model);
  fs << "rms_px" << c.rms_px;
  fs << "sigma_px" << c.sigma_px;
  fs << "observations" << c.observations;
  fs << "views" << static_cast<int>(c.view_rms_px.size());
  fs << "view_rms_px" << c.view_rms_px;
  fs << "fx_std" << c.std.fx << "fy_std" << c.std.fy << "cx_std" << c.std.cx << "cy_std" << c.std.cy;
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(i) = c.std.distortion[i];
  fs << "distortion_coefficients_std" << d;
  fs << "}";
}

}  // namespace

bool RigSessionOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  std::string w;
  if (!camera.Check(&w)) return fail("camera: " + w);
  if (!projector.Check(&w)) return fail("projector: " + w);
  if (!mapping.Check(&w)) return fail("mapping: " + w);
  if (!decode.Check(&w)) return fail("decode: " + w);
  if (board_image != "texture" && board_image != "max-cue") return fail("board_image must be texture or max-cue");
  return true;
}

base::StatusOr<CameraSessionResult> CalibrateCameraFromImages(const std::vector<std::string>& images,
                                                              const calib::BoardSpec& board,
                                                              const calib::CameraCalibrationOptions& options,
                                                              const calib::DetectionOptions& detection,
                                                              base::JobContext* job) {
  if (images.empty()) return Status::InvalidArgument("no images given");
  if (job) {
    job->SetPlan({{"detect", 3}, {"bundle adjustment", 1}});
    job->BeginStage("detect", static_cast<int>(images.size()), "finding the board");
  }
  RigSessionOptions o;
  o.camera = options;
  o.detection = detection;
  CalibrationViewSet set(CalibrationViewSet::Kind::kCamera, board, o);
  for (const auto& path : images) {
    auto r = set.AddImageFile(path);
    if (!r.ok()) return r.status();
    if (job && !job->Step(path)) return Status::Cancelled();
  }
  auto c = set.SolveCamera(job);
  if (!c.ok()) return c.status();
  CameraSessionResult out;
  out.calibration = *c;
  out.views = set.reports();
  for (const auto& v : set.views()) out.observations.push_back(v.camera);
  return out;
}

namespace {

// Every image into `set` (the omni board finder); kNoSignal when the board is in none.
Status DetectOmniImages(const std::vector<std::string>& images, const calib::DetectionOptions& detection,
                        base::JobContext* job, CalibrationViewSet* set) {
  if (images.empty()) return Status::InvalidArgument("no images given");
  if (job) job->BeginStage("detect", static_cast<int>(images.size()), "finding the board");
  set->mutable_options().detection = detection;
  // Bent boards near a fisheye's rim: the detector, then rectified views (calib/omni_detect.h).
  set->SetDetector(OmniBoardDetector());
  for (const auto& path : images) {
    auto r = set->AddImageFile(path);
    if (!r.ok()) return r.status();
    if (job && !job->Step(path)) return Status::Cancelled();
  }
  if (set->views().empty())
    return Status::NoSignal("the " + set->board().ToString() + " board is in none of the " + std::to_string(images.size()) +
                            " images (is the board spec right: inner corners, columns x rows?)");
  return Status::Ok();
}

OmniSessionResult OmniSession(const CalibrationViewSet& set, const calib::OmniCalibration& cal) {
  OmniSessionResult out;
  out.calibration = cal;
  out.views = set.reports();
  out.image_size = set.image_size();
  // The calibration's own verdicts on the views the detector kept.
  for (const auto& r : cal.views)
    for (auto& v : out.views)
      if (v.source == r.name && v.used && !r.used) {
        v.used = false;
        v.problem = r.problem;
      }
  return out;
}

}  // namespace

base::StatusOr<OmniSessionResult> CalibrateOmniFromImages(const std::vector<std::string>& images,
                                                          const calib::BoardSpec& board,
                                                          const calib::OmniCalibrationOptions& options,
                                                          const calib::DetectionOptions& detection,
                                                          base::JobContext* job) {
  if (job) job->SetPlan({{"detect", 2}, {"omni calibration", 1}});
  CalibrationViewSet set(CalibrationViewSet::Kind::kCamera, board);
  FRINGE_RETURN_IF_ERROR(DetectOmniImages(images, detection, job, &set));
  auto cal = set.SolveOmni(options, job);
  if (!cal.ok()) return cal.status();
  return OmniSession(set, *cal);
}

base::StatusOr<OmniSessionResult> CheckOmniModelOnImages(const geometry::TaylorOmniCamera& camera,
                                                         const std::vector<std::string>& images,
                                                         const calib::BoardSpec& board,
                                                         const calib::DetectionOptions& detection, base::JobContext* job) {
  CalibrationViewSet set(CalibrationViewSet::Kind::kCamera, board);
  FRINGE_RETURN_IF_ERROR(DetectOmniImages(images, detection, job, &set));
  auto check = set.CheckOmni(camera);
  if (!check.ok()) return check.status();
  return OmniSession(set, *check);
}

base::StatusOr<RigSessionResult> SolveRig(std::vector<calib::ViewObservations> camera_views,
                                          std::vector<calib::ViewObservations> projector_views, int camera_width,
                                          int camera_height, int projector_width, int projector_height,
                                          const RigSessionOptions& options, base::JobContext* job) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("rig calibration options: " + why);
  RigSessionResult out;
  auto cam = calib::CalibrateCamera(camera_views, camera_width, camera_height, options.camera, job);
  if (!cam.ok()) return cam.status().WithContext("camera");
  auto proj = calib::CalibrateCamera(projector_views, projector_width, projector_height, options.projector, job);
  if (!proj.ok()) return proj.status().WithContext("projector");
  auto stereo = calib::CalibrateStereo(*cam, camera_views, *proj, projector_views, options.stereo, job);
  if (!stereo.ok()) return stereo.status().WithContext("stereo");
  out.camera = *cam;
  out.projector = *proj;
  out.stereo = *stereo;
  out.rig.camera = stereo->a;
  out.rig.projector = stereo->b;
  out.rig.projector_from_camera = stereo->b_from_a;
  out.camera_observations = std::move(camera_views);
  out.projector_observations = std::move(projector_views);
  return out;
}

base::StatusOr<RigView> ObserveRigView(const std::string& name, const std::vector<cv::Mat>& frames,
                                       const patterns::PatternSequence& sequence, const calib::BoardSpec& board,
                                       const RigSessionOptions& options) {
  RigView out;
  ViewReport& r = out.report;
  r.source = name;
  decode::DecodeResult dec;
  Status s = decode::DecodeSequence(sequence, frames, options.decode, &dec);
  if (!s.ok()) {
    if (s.code() != base::StatusCode::kNoSignal) return s.WithContext(name);
    r.problem = s.message();
    return out;
  }
  if (!dec.vertical.present || !dec.horizontal.present) {
    return Status::BadInput(name + "/sequence.json: projector calibration needs phase-shift sets in both "
                            "directions (vertical and horizontal fringes); this folder has only " +
                            std::string(dec.vertical.present ? "vertical" : "horizontal") + " ones");
  }
  if (options.board_image == "max-cue") {
    // The coarsest vertical set (the largest pitch), its frames' per-pixel maximum.
    int best = -1, offset = 0, best_offset = 0;
    double pitch = 0;
    for (int g = 0; g < static_cast<int>(sequence.groups.size()); ++g) {
      const auto& grp = sequence.groups[g];
      if (grp.type == patterns::GroupType::kPhaseShift && grp.direction == patterns::Direction::kVertical &&
          grp.pitch_px > pitch) {
        pitch = grp.pitch_px;
        best = g;
        best_offset = offset;
      }
      offset += grp.FrameCount();
    }
    out.board_image = frames[best_offset].clone();
    for (int k = 1; k < sequence.groups[best].FrameCount(); ++k)
      cv::max(out.board_image, frames[best_offset + k], out.board_image);
  } else {
    dec.texture.convertTo(out.board_image, dec.full_scale > 255 ? CV_16U : CV_8U);
  }
  auto d = calib::DetectBoard(out.board_image, board, options.detection);
  if (!d.ok()) {
    r.problem = d.status().message();
    return out;
  }
  out.camera = calib::ObservationsFromDetection(name, board, *d);
  calib::CornerMappingReport mr;
  // Only corners inside the projector's image count: the rule the projector's calibration checks
  // its points with, so a view listed as usable is one its solve takes.
  calib::CornerMappingOptions mapping = options.mapping;
  mapping.projector = cv::Size(sequence.projector_width, sequence.projector_height);
  auto pv = calib::MapCornersToProjector(out.camera, dec.vertical.coordinate, dec.horizontal.coordinate, dec.mask,
                                         mapping, &mr);
  if (!pv.ok()) return pv.status().WithContext(name);
  out.projector = *pv;
  r.corners = static_cast<int>(out.camera.image.size());
  r.projector_points = mr.mapped;
  if (mr.mapped < 6) {
    r.problem = "only " + std::to_string(mr.mapped) + " of " + std::to_string(r.corners) +
                " corners have decoded phase around them (board outside the projector's light?)";
  } else {
    r.used = true;
    const int no_phase = mr.dropped - mr.outside;
    if (no_phase > 0) r.problem = std::to_string(no_phase) + " corners without decoded phase around them were left out";
    if (mr.outside > 0)
      r.problem += std::string(r.problem.empty() ? "" : "; ") + std::to_string(mr.outside) +
                   " corners mapped outside the projector's image were left out";
  }
  return out;
}

base::StatusOr<RigSessionResult> CalibrateRigFromFolders(const std::vector<std::string>& folders,
                                                         const calib::BoardSpec& board,
                                                         const RigSessionOptions& options, base::JobContext* job) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("rig calibration options: " + why);
  if (folders.empty()) return Status::InvalidArgument("no capture folders given");
  if (job) {
    job->SetPlan({{"decode", 6}, {"bundle adjustment", 1}});
    job->BeginStage("decode", static_cast<int>(folders.size()), "decoding the board poses");
  }
  CalibrationViewSet set(CalibrationViewSet::Kind::kRig, board, options);
  for (const auto& dir : folders) {
    auto r = set.AddCaptureFolder(dir);
    if (!r.ok()) return r.status();
    if (job && !job->Step(dir)) return Status::Cancelled();
  }
  // The camera is calibrated on all its corners (as OpenCV's procedure does); the stereo solve
  // pairs the corners both devices saw by board position.
  return set.SolveRig(job);
}

base::StatusOr<StereoSessionResult> CalibrateStereoFromImages(const std::vector<std::string>& left,
                                                              const std::vector<std::string>& right,
                                                              const calib::BoardSpec& board,
                                                              const calib::CameraCalibrationOptions& options,
                                                              const calib::StereoCalibrationOptions& stereo,
                                                              base::JobContext* job) {
  if (left.size() != right.size()) {
    return Status::InvalidArgument("stereo: " + std::to_string(left.size()) + " left images but " +
                                   std::to_string(right.size()) + " right images (they must pair up)");
  }
  // Only poses where both cameras see the board count; each image is read and searched once.
  StereoSessionResult out;
  cv::Size size_a, size_b;
  if (job) {
    job->SetPlan({{"detect", 3}, {"bundle adjustment", 1}});
    job->BeginStage("detect", static_cast<int>(left.size()), "finding the board in both cameras");
  }
  for (size_t i = 0; i < left.size(); ++i) {
    auto a = devices::ReadCapture(left[i]);
    if (!a.ok()) return a.status();
    auto b = devices::ReadCapture(right[i]);
    if (!b.ok()) return b.status();
    if (size_a.empty()) {
      size_a = a->size();
      size_b = b->size();
    } else if (a->size() != size_a || b->size() != size_b) {
      return Status::BadInput((a->size() != size_a ? left[i] : right[i]) + ": image size differs from the first pair's");
    }
    auto da = calib::DetectBoard(*a, board), db = calib::DetectBoard(*b, board);
    ViewReport v;
    v.source = left[i] + " + " + right[i];
    if (da.ok() && db.ok()) {
      v.used = true;
      v.corners = static_cast<int>(da->ids.size());
      out.a.observations.push_back(calib::ObservationsFromDetection(left[i], board, *da));
      out.b.observations.push_back(calib::ObservationsFromDetection(right[i], board, *db));
    } else {
      v.problem = !da.ok() ? left[i] + ": " + da.status().message() : right[i] + ": " + db.status().message();
    }
    out.a.views.push_back(v);
    if (job && !job->Step(v.source)) return Status::Cancelled();
  }
  const int used = static_cast<int>(out.a.observations.size());
  if (used < std::max(1, options.min_views)) return TooFewViews(out.a.views, used, board, options.min_views);
  // Two cameras see the board at different places; the same image on both sides would give a
  // zero baseline (which no reader accepts).
  int same = 0;
  for (int i = 0; i < used; ++i)
    same += calib::RepeatedViews({out.a.observations[i], out.b.observations[i]})[1] == 0;
  if (same == used)
    return Status::BadInput("stereo: the left and right images show the board at the same place in every pair (" +
                            left[0] + " and " + right[0] + "): the same images for both cameras?");
  auto a = calib::CalibrateCamera(out.a.observations, size_a.width, size_a.height, options, job);
  if (!a.ok()) return a.status().WithContext("left camera");
  auto b = calib::CalibrateCamera(out.b.observations, size_b.width, size_b.height, options, job);
  if (!b.ok()) return b.status().WithContext("right camera");
  auto s = calib::CalibrateStereo(*a, out.a.observations, *b, out.b.observations, stereo, job);
  if (!s.ok()) return s.status();
  out.a.calibration = *a;
  out.b.calibration = *b;
  out.b.views = out.a.views;
  out.stereo = *s;
  return out;
}

namespace {

base::StatusOr<calib::PhaseErrorReport> PhaseError(const devices::DeviceSet& dev, const patterns::PatternSequence& seq,
                                                   const decode::DecodeOptions& o, base::JobContext* job) {
  std::vector<std::vector<cv::Mat>> frames;
  FRINGE_RETURN_IF_ERROR(CaptureSequence(dev, seq, CaptureOptions{}, &frames, job));
  decode::DecodeResult dec;
  FRINGE_RETURN_IF_ERROR(decode::DecodeSequence(seq, frames[0], o, &dec));
  const decode::DirectionMaps& d = dec.vertical.present ? dec.vertical : dec.horizontal;
  return calib::ResidualPhaseError(d.absolute, dec.mask);
}

}  // namespace

base::StatusOr<GammaSessionResult> CalibrateGamma(const devices::DeviceSet& dev, const patterns::PatternSequence& fringes,
                                                  const GammaSessionOptions& o, base::JobContext* job) {
  if (!dev.camera || !dev.projector) return Status::InvalidArgument("gamma: no camera or projector");
  if (o.levels < 5 || o.levels > 256) return Status::InvalidArgument("gamma: levels must be in [5, 256]");
  patterns::PatternSequence ramp;
  ramp.projector_width = fringes.projector_width;
  ramp.projector_height = fringes.projector_height;
  ramp.AddRamp(o.levels);
  if (job) {
    job->SetPlan({{"ramp", 1}, {"check", o.check_phase ? 2 : 0}});
    job->BeginStage("ramp", o.levels, "projecting the grey ramp");
  }
  std::vector<std::vector<cv::Mat>> frames;
  FRINGE_RETURN_IF_ERROR(CaptureSequence(dev, ramp, CaptureOptions{}, &frames, job));
  std::vector<double> levels;
  for (const auto& g : ramp.groups) levels.push_back(g.level);
  GammaSessionResult r;
  auto curve = calib::MeasureResponse(frames[0], levels, o.response);
  if (!curve.ok()) return curve.status();
  r.curve = *curve;
  auto fit = calib::FitGamma(r.curve, o.lut_size);
  if (!fit.ok()) return fit.status();
  r.gamma = *fit;
  if (o.check_phase) {
    if (job) job->BeginStage("check", 2 * fringes.FrameCount(), "phase error without and with the LUT");
    patterns::PatternSequence plain = fringes, compensated = fringes;
    plain.precompensation.clear();
    compensated.precompensation = r.gamma.lut;
    auto before = PhaseError(dev, plain, o.decode, job);
    if (!before.ok()) return before.status().WithContext("phase check without the LUT");
    auto after = PhaseError(dev, compensated, o.decode, job);
    if (!after.ok()) return after.status().WithContext("phase check with the LUT");
    r.before = *before;
    r.after = *after;
    r.checked = true;
  }
  return r;
}

base::StatusOr<GammaSessionResult> CalibrateGammaFromFolder(const std::string& ramp_dir, const GammaSessionOptions& o) {
  auto folder = devices::OpenCaptureFolder(ramp_dir);
  if (!folder.ok()) return folder.status();
  std::vector<double> levels;
  for (const auto& g : folder->sequence.groups) {
    if (g.type != patterns::GroupType::kFlat)
      return Status::BadInput(ramp_dir + "/sequence.json: a gamma ramp lists only \"flat\" groups (one level each)");
    levels.push_back(g.level);
  }
  std::vector<cv::Mat> frames;
  FRINGE_RETURN_IF_ERROR(devices::LoadCaptures(*folder, &frames));
  GammaSessionResult r;
  auto curve = calib::MeasureResponse(frames, levels, o.response);
  if (!curve.ok()) return curve.status().WithContext(ramp_dir);
  r.curve = *curve;
  auto fit = calib::FitGamma(r.curve, o.lut_size);
  if (!fit.ok()) return fit.status().WithContext(ramp_dir);
  r.gamma = *fit;
  return r;
}

base::Status WriteGammaCalibration(const std::string& path, const GammaSessionResult& r) {
  return geometry::WriteStorage(path, [&](cv::FileStorage& fs) {
    fs << "gamma" << r.gamma.gamma << "fit_rms" << r.gamma.fit_rms;
    fs << "levels" << r.curve.levels << "response" << r.curve.response << "normalized" << r.gamma.normalized;
    fs << "lut" << r.gamma.lut;
    if (r.checked) {
      fs << "phase_error_before_rad" << r.before.rms_rad << "phase_error_after_rad" << r.after.rms_rad;
    }
  });
}

base::StatusOr<std::vector<double>> ReadGammaLut(const std::string& path) {
  std::vector<double> lut;
  Status st = geometry::ReadStorage(path, [&](const cv::FileNode& root) -> Status {
    const cv::FileNode node = root["lut"];
    if (node.empty()) return Status::BadInput("lut: missing (not a gamma calibration)");
    if (!node.isSeq() || node.size() < 2 || node.size() > 65536)
      return Status::BadInput("lut: expected a list of 2 to 65536 numbers");
    for (const auto& v : node) {
      if (!v.isReal() && !v.isInt()) return Status::BadInput("lut: expected numbers");
      lut.push_back(static_cast<double>(v));
    }
    patterns::PatternSequence check;
    check.precompensation = lut;
    check.AddRamp(2);
    std::string why;
    if (!check.Check(&why)) return Status::BadInput(why);
    return Status::Ok();
  });
  if (!st.ok()) return st;
  return lut;
}

base::Status WriteCameraCalibrationReport(const std::string& path, const calib::CameraCalibration& c,
                                          const calib::BoardSpec& board) {
  return geometry::WriteCameraCalibration(path, c.camera, [&](cv::FileStorage& fs) {
    fs << "board" << board.ToString() << "calibration_time" << Now();
    WriteStd(fs, "calibration", c);
  });
}

base::Status WriteRigCalibrationReport(const std::string& path, const RigSessionResult& r,
                                       const calib::BoardSpec& board) {
  return geometry::WriteRigCalibration(path, r.rig, [&](cv::FileStorage& fs) {
    fs << "board" << board.ToString() << "calibration_time" << Now();
    WriteStd(fs, "camera_calibration", r.camera);
    WriteStd(fs, "projector_calibration", r.projector);
    fs << "stereo_calibration" << "{";
    fs << "rms_px" << r.stereo.rms_px;
    fs << "view_rms_px" << r.stereo.view_rms_px;
    cv::Mat t(3, 1, CV_64F), rot(3, 1, CV_64F);
    for (int i = 0; i < 3; ++i) {
      t.at<double>(i) = r.stereo.translation_std(i);
      rot.at<double>(i) = r.stereo.rotation_std_deg(i);
    }
    fs << "translation_std" << t << "rotation_std_deg" << rot;
    fs << "}";
  });
}

CalibrationFileInfo ReadCalibrationInfo(const std::string& path) {
  CalibrationFileInfo info;
  (void)geometry::ReadStorage(path, [&](const cv::FileNode& fs) {
    for (const char* node : {"stereo_calibration", "calibration", "camera_calibration"}) {
      if (!fs[node].empty() && fs[node]["rms_px"].isReal()) {
        info.rms_px = static_cast<double>(fs[node]["rms_px"]);
        break;
      }
    }
    if (fs["calibration_time"].isString()) info.date = static_cast<std::string>(fs["calibration_time"]);
    return Status::Ok();
  });
  if (info.date.empty()) {
    std::error_code ec;
    const auto t = std::filesystem::last_write_time(path, ec);
    if (!ec) {
      const auto sys = std::chrono::time_point_cast<std::chrono::system_clock::duration>(
          t - std::filesystem::file_time_type::clock::now() + std::chrono::system_clock::now());
      const std::time_t tt = std::chrono::system_clock::to_time_t(sys);
      char buf[32];
      std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M", std::localtime(&tt));
      info.date = buf;
    }
  }
  return info;
}

std::string BriefReport(const calib::CameraCalibration& c, const std::string& who) {
  char buf[192];
  std::snprintf(buf, sizeof(buf), "%s %dx%d %s: RMS %.4f px over %d points in %zu views", who.c_str(), c.camera.width,
                c.camera.height, calib::DistortionModelName(c.model), c.rms_px, c.observations, c.view_rms_px.size());
  return buf;
}

std::string BriefReport(const RigSessionResult& r) {
  char buf[192];
  std::snprintf(buf, sizeof(buf), "camera RMS %.4f px, projector RMS %.4f px, stereo RMS %.4f px; baseline %.1f mm",
                r.camera.rms_px, r.projector.rms_px, r.stereo.rms_px, r.rig.projector_from_camera.translation.norm());
  return buf;
}

std::string FullReport(const calib::CameraCalibration& c, const std::string& who) {
  const auto& k = c.camera;
  std::string s = BriefReport(c, who) + "\n";
  char buf[256];
  std::snprintf(buf, sizeof(buf), "  fx %.3f ± %.3f  fy %.3f ± %.3f  cx %.3f ± %.3f  cy %.3f ± %.3f\n", k.fx, c.std.fx,
                k.fy, c.std.fy, k.cx, c.std.cx, k.cy, c.std.cy);
  s += buf;
  const char* names[] = {"k1", "k2", "p1", "p2", "k3"};
  const auto free = calib::FreeDistortion(c.model);
  std::string d;
  for (int i = 0; i < 5; ++i)
    if (free[i]) {
      std::snprintf(buf, sizeof(buf), " %s %.5f ± %.5f", names[i], k.distortion[i], c.std.distortion[i]);
      d += buf;
    }
  if (!d.empty()) s += " " + d + "\n";
  s += "  per view RMS:";
  for (double v : c.view_rms_px) {
    std::snprintf(buf, sizeof(buf), " %.3f", v);
    s += buf;
  }
  return s + "\n";
}

std::string FullReport(const RigSessionResult& r) {
  std::string s = FullReport(r.camera, "camera") + FullReport(r.projector, "projector");
  const auto& t = r.rig.projector_from_camera.translation;
  const auto& ts = r.stereo.translation_std;
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "stereo: RMS %.4f px, projector_from_camera translation (%.3f, %.3f, %.3f) mm ± (%.3f, %.3f, %.3f)\n",
                r.stereo.rms_px, t(0), t(1), t(2), ts(0), ts(1), ts(2));
  return s + buf;
}

std::string BriefReport(const calib::OmniCalibration& c) {
  long points = 0;
  for (const auto& v : c.views)
    if (v.used) points += static_cast<long>(v.residuals.size());
  char buf[256];
  std::snprintf(buf, sizeof(buf), "omni (Taylor, degree %d) %dx%d: RMS %.4f px over %ld points in %d views; centre (%.2f, %.2f)",
                c.camera.Degree(), c.camera.width, c.camera.height, c.rms_px, points, c.ViewsUsed(), c.camera.xc, c.camera.yc);
  return buf;
}

std::string TruthReport(const calib::OmniCalibration& c, const geometry::EquidistantFisheye& truth,
                        const std::vector<Eigen::Vector2d>& corners) {
  double rmax = 0;
  for (const auto& p : corners) rmax = std::max(rmax, std::hypot(p.x() - truth.xc, p.y() - truth.yc));
  const geometry::RayAgreement a = geometry::CompareRays(c.camera, truth, truth.xc, truth.yc, 0, rmax);
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "  the exact lens: equidistant %.0f°, centre (%.2f, %.2f), %.2f px/rad\n"
                "  its rays vs the result's out to the farthest corner (%.0f° off the axis): mean %.3f°, worst %.3f°\n",
                2 * truth.max_theta * 180 / M_PI, truth.xc, truth.yc, truth.k, rmax / truth.k * 180 / M_PI, a.mean_deg,
                a.worst_deg);
  return buf;
}

std::string FullReport(const calib::OmniCalibration& c) {
  std::string s = BriefReport(c) + "\n";
  char buf[256];
  auto sd = [&](size_t i) { return i < c.std_dev.size() ? c.std_dev[i] : 0.0; };
  std::snprintf(buf, sizeof(buf), "  centre x %.3f ± %.3f, y %.3f ± %.3f px; linear steps RMS %.4f px\n", c.camera.xc, sd(0), c.camera.yc,
                sd(1), c.linear_rms_px);
  s += buf;
  std::snprintf(buf, sizeof(buf), "  affine c %.6f ± %.6f, d %.6f ± %.6f, e %.6f ± %.6f\n", c.camera.c, sd(2), c.camera.d, sd(3), c.camera.e,
                sd(4));
  s += buf;
  for (int i = 0; i <= c.camera.Degree(); ++i) {
    if (i == 1) {
      s += "  a1 = 0 (the toolbox form)\n";
      continue;
    }
    std::snprintf(buf, sizeof(buf), "  a%d %+.6e ± %.1e\n", i, c.camera.poly[i], sd(i == 0 ? 5 : 4 + i));
    s += buf;
  }
  std::snprintf(buf, sizeof(buf), "  inverse polynomial: degree %zu, max error %.4f px\n", c.camera.inverse.empty() ? 0 : c.camera.inverse.size() - 1,
                c.camera.inverse_max_error_px);
  s += buf;
  for (const auto& d : c.degrees)
    if (d.heldout_rms_px > 0) {
      std::snprintf(buf, sizeof(buf), "  degree %d: %.4f px on all views, %.4f px held out\n", d.degree, d.train_rms_px, d.heldout_rms_px);
      s += buf;
    }
  for (const auto& v : c.views) {
    if (v.used)
      std::snprintf(buf, sizeof(buf), "  %s: RMS %.4f px (mean %.4f ± %.4f)\n", v.name.c_str(), v.rms_px, v.mean_px, v.std_px);
    else
      std::snprintf(buf, sizeof(buf), "  %s: not used (%s)\n", v.name.c_str(), v.problem.c_str());
    s += buf;
  }
  return s;
}

base::Status WriteOmniCalibrationReport(const std::string& path, const calib::OmniCalibration& c, const calib::BoardSpec& board) {
  std::vector<double> view_rms;
  for (const auto& v : c.views)
    if (v.used) view_rms.push_back(v.rms_px);
  return geometry::WriteOmniYaml(path, c.camera, [&](cv::FileStorage& fs) {
    fs << "rms_px" << c.rms_px << "linear_rms_px" << c.linear_rms_px << "views_used" << c.ViewsUsed();
    fs << "view_rms_px" << view_rms;
    if (!c.std_dev.empty()) fs << "std_dev" << c.std_dev;  // xc, yc, c, d, e, a0, a2, …
    fs << "board" << board.ToString();
  });
}

}  // namespace fringe::pipeline

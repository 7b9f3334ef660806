#pragma once
// Calibration without hardware: a chessboard in front of the virtual rig, in poses that both the
// camera and the projector see whole, rendered as the captures a real session would give — a
// board image per pose for camera calibration and, per pose, fringes in both directions for
// projector calibration. The exact rig is written next to them, so every result can be checked.
#include <random>
#include <string>
#include <vector>

#include "core/base/job.h"
#include "core/calib/board.h"
#include "core/geometry/calibration_io.h"
#include "core/geometry/omni_camera.h"
#include "core/sim/presets.h"

namespace fringe::pipeline {

struct BoardPoseOptions {
  double min_tilt_deg = 15, max_tilt_deg = 40;  ///< tilt about a random in-plane axis
  double max_spin_deg = 20;                     ///< rotation in the board's plane
  double min_distance_mm = 380, max_distance_mm = 650;
  int border_px = 5;  ///< every corner at least this far inside both images
};

/// `n` camera_from_board poses (board frame as calib::BoardSpec::ObjectPoints) whose corners lie
/// inside both devices' images; fewer if the rig cannot see the board whole that often.
std::vector<geometry::Rigid3> RandomBoardPoses(const calib::BoardSpec& board, const geometry::RigCalibration& rig,
                                               int n, const BoardPoseOptions& options, std::mt19937* rng);

/// The virtual rig's scene with a chessboard (white margin of `margin_mm`) at `camera_from_board`
/// in front of a dark wall at 900 mm. Only chessboards can be rendered.
base::StatusOr<sim::Scene> BoardScene(const calib::BoardSpec& board, const geometry::Rigid3& camera_from_board,
                                      double margin_mm);

/// The standard rig with lens distortion on both devices (camera k1 −0.08, k2 0.05; projector k1
/// 0.04, k2 −0.02): the calibration workflow's default virtual rig.
geometry::RigCalibration DistortedStandardRig();

/// The omni calibration's virtual camera: an equidistant fisheye of 185° on a 960×768 sensor (a
/// usual fisheye camera's), centred a fraction of a pixel off the image centre, the image circle
/// 0.48 × the image height.
geometry::EquidistantFisheye VirtualFisheye();

/// Room light for boards the projector does not reach (a fisheye sees far beyond its field):
/// ambient 0.85 of the projector's white, the projector 0.1.
sim::RenderOptions RoomLight(sim::RenderOptions options);

/// Fringes for projector calibration: 3-step, 16 periods + a 1-period cue, both directions.
patterns::PatternSequence CalibrationSequence(int projector_width, int projector_height);

struct VirtualCalibrationSet {
  calib::BoardSpec board = *calib::BoardSpec::Parse("chessboard:9x6:25mm");
  int views = 8;
  uint64_t seed = 1;
  BoardPoseOptions poses;
  geometry::RigCalibration rig = DistortedStandardRig();
  sim::RenderOptions render;
  bool fringes = true;  ///< also render each pose's fringe captures (for `calibrate projector`)
};

/// Writes DIR/board_NN.png (the board under white light), DIR/view_NN/ (sequence.json + frames)
/// when `fringes`, DIR/calibration.yaml (the exact rig) and DIR/poses.json (camera_from_board).
base::Status WriteVirtualCalibrationSet(const std::string& dir, const VirtualCalibrationSet& set,
                                        base::JobContext* job = nullptr);

}  // namespace fringe::pipeline

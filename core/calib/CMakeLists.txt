fringe_add_library(calib
  SOURCES board.cc camera_calibration.cc projector_mapping.cc gamma.cc omni_calibration.cc omni_synthetic.cc omni_detect.cc
  PUBLIC_LINKS fringe::geometry fringe::base Eigen3::Eigen opencv_core Ceres::ceres
  PRIVATE_LINKS opencv_calib3d opencv_imgproc opencv_aruco)

fringe_add_library(geometry
  SOURCES camera.cc triangulation.cc calibration_io.cc
  PUBLIC_LINKS fringe::base Eigen3::Eigen opencv_core opencv_imgproc)

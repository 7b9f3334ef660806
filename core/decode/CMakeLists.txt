fringe_add_library(decode
  SOURCES phase.cc unwrap.cc spatial_unwrap.cc decoder.cc
  PUBLIC_LINKS fringe::patterns fringe::base Eigen3::Eigen opencv_core opencv_imgproc)

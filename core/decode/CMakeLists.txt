fringe_add_library(decode
  SOURCES phase.cc unwrap.cc spatial_unwrap.cc absolute_phase.cc colour.cc graycode.cc inverse_map.cc decoder.cc
  PUBLIC_LINKS fringe::patterns fringe::geometry fringe::base Eigen3::Eigen opencv_core opencv_imgproc)

fringe_add_library(geometry
  SOURCES camera.cc triangulation.cc calibration_io.cc sensor.cc omni_camera.cc omni_io.cc omni_warp.cc omni_sfm.cc
  PUBLIC_LINKS fringe::base Eigen3::Eigen opencv_core opencv_imgproc
  PRIVATE_LINKS nlohmann_json::nlohmann_json)

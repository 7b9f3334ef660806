fringe_add_library(pipeline
  SOURCES scan.cc capture.cc preview.cc evaluate.cc project.cc maps_io.cc calibrate.cc calibration_views.cc virtual_calibration.cc
          colour_calibration.cc live3d.cc graycode_study.cc options_schema.cc
  PUBLIC_LINKS fringe::calib fringe::devices fringe::mesh fringe::reconstruct fringe::decode fringe::sim
               fringe::geometry fringe::patterns fringe::base
  PRIVATE_LINKS opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)

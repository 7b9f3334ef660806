fringe_add_library(devices
  SOURCES virtual_devices.cc folder_camera.cc factory.cc
  PUBLIC_LINKS fringe::sim fringe::patterns fringe::base opencv_core
  PRIVATE_LINKS opencv_imgcodecs)

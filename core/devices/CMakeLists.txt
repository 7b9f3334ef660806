fringe_add_library(devices
  SOURCES device.cc virtual_devices.cc folder_camera.cc factory.cc sync.cc pixel_formats.cc
          video_camera.cc aravis_camera.cc aravis_fake.cc
  PUBLIC_LINKS fringe::sim fringe::patterns fringe::base opencv_core
  PRIVATE_LINKS opencv_imgcodecs opencv_imgproc opencv_videoio)
if(FRINGE_HAS_ARAVIS)
  target_compile_definitions(fringe_devices PRIVATE FRINGE_WITH_ARAVIS)
  target_link_libraries(fringe_devices PRIVATE PkgConfig::ARAVIS)
endif()

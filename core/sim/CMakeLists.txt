fringe_add_library(sim
  SOURCES scene.cc renderer.cc presets.cc
  PUBLIC_LINKS fringe::patterns fringe::geometry fringe::base opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE_LINKS fringe::mesh fringe::registration nlohmann_json::nlohmann_json)
target_compile_definitions(fringe_sim PRIVATE
  FRINGE_SOURCE_RESOURCE_DIR="${PROJECT_SOURCE_DIR}/resources"
  FRINGE_INSTALL_RESOURCE_DIR="${CMAKE_INSTALL_PREFIX}/share/fringe-studio")

# PCL stays inside pcl_backend.cc (its headers are slow to compile and never reach public headers).
fringe_add_library(registration
  SOURCES registration.cc pcl_backend.cc poses_io.cc
  PUBLIC_LINKS fringe::geometry fringe::base Eigen3::Eigen
  PRIVATE_LINKS FringePCL::registration FringePCL::features FringePCL::surface FringePCL::kdtree
                FringePCL::search FringePCL::common Ceres::ceres opencv_core nlohmann_json::nlohmann_json)

# PCL stays inside pcl_filters.cc: its headers are slow to compile and never reach public headers.
fringe_add_library(mesh
  SOURCES organized_mesh.cc filters.cc pcl_filters.cc ply_io.cc obj_io.cc mesh_io.cc
  PUBLIC_LINKS fringe::geometry fringe::base
  PRIVATE_LINKS FringePCL::filters FringePCL::kdtree FringePCL::search FringePCL::common opencv_imgcodecs)

# FindFringePCL: imports the PCL libraries Fringe Studio uses as FringePCL::<component>.
#
# PCL's own CMake config adds VTK::GUISupportQt (built against Qt5 on Debian 12) to the
# variable listing all its libraries, which breaks a Qt6 program; the PCL .so files do not link Qt,
# so this module imports just them.
#
#   find_package(FringePCL REQUIRED COMPONENTS common kdtree search filters)
#
# Sets FringePCL_FOUND, FringePCL_INCLUDE_DIR, and one imported target per component.
# Component dependencies (kdtree -> flann, everything -> common) are added automatically.

find_path(FringePCL_INCLUDE_DIR pcl/pcl_config.h PATH_SUFFIXES pcl-1.13 pcl-1.14 pcl-1.12)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Boost QUIET)
find_library(FringePCL_FLANN_LIBRARY NAMES flann_cpp)
find_library(FringePCL_LZ4_LIBRARY NAMES lz4)

set(_fringe_pcl_deps_common "")
set(_fringe_pcl_deps_octree common)
set(_fringe_pcl_deps_kdtree common)
set(_fringe_pcl_deps_search common kdtree octree)
set(_fringe_pcl_deps_sample_consensus common search)
set(_fringe_pcl_deps_filters common search kdtree octree sample_consensus)
set(_fringe_pcl_deps_features common search kdtree octree filters)
set(_fringe_pcl_deps_registration common search kdtree octree filters features sample_consensus)
set(_fringe_pcl_deps_surface common search kdtree octree)

# Close the requested set over its dependencies.
set(_fringe_pcl_all ${FringePCL_FIND_COMPONENTS})
foreach(_pass RANGE 3)
  foreach(_c IN LISTS _fringe_pcl_all)
    list(APPEND _fringe_pcl_all ${_fringe_pcl_deps_${_c}})
  endforeach()
  list(REMOVE_DUPLICATES _fringe_pcl_all)
endforeach()

set(_fringe_pcl_missing "")
foreach(_c IN LISTS _fringe_pcl_all)
  find_library(FringePCL_${_c}_LIBRARY NAMES pcl_${_c})
  if(NOT FringePCL_${_c}_LIBRARY)
    list(APPEND _fringe_pcl_missing ${_c})
  endif()
endforeach()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(FringePCL
  REQUIRED_VARS FringePCL_INCLUDE_DIR FringePCL_common_LIBRARY FringePCL_FLANN_LIBRARY
  REASON_FAILURE_MESSAGE "install libpcl-dev (scripts/install-deps.sh), missing: ${_fringe_pcl_missing}")

if(FringePCL_FOUND)
  foreach(_c IN LISTS _fringe_pcl_all)
    if(NOT TARGET FringePCL::${_c} AND FringePCL_${_c}_LIBRARY)
      add_library(FringePCL::${_c} SHARED IMPORTED)
      set_target_properties(FringePCL::${_c} PROPERTIES
        IMPORTED_LOCATION "${FringePCL_${_c}_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${FringePCL_INCLUDE_DIR}"
        INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${FringePCL_INCLUDE_DIR}")
      set(_links Eigen3::Eigen)
      foreach(_d IN LISTS _fringe_pcl_deps_${_c})
        list(APPEND _links FringePCL::${_d})
      endforeach()
      if(_c STREQUAL "kdtree")
        list(APPEND _links ${FringePCL_FLANN_LIBRARY})
        if(FringePCL_LZ4_LIBRARY)
          list(APPEND _links ${FringePCL_LZ4_LIBRARY})
        endif()
      endif()
      if(TARGET Boost::headers)
        list(APPEND _links Boost::headers)
      endif()
      set_target_properties(FringePCL::${_c} PROPERTIES INTERFACE_LINK_LIBRARIES "${_links}")
    endif()
  endforeach()
endif()
mark_as_advanced(FringePCL_INCLUDE_DIR FringePCL_FLANN_LIBRARY FringePCL_LZ4_LIBRARY)

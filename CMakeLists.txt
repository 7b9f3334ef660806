cmake_minimum_required(VERSION 3.22)
project(FringeStudio VERSION 0.1.0 LANGUAGES C CXX)

# C is enabled on purpose: VTK's MPI module asks for it when the GUI finds VTK.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FRINGE_BUILD_GUI "Build the Qt6 studio (ui/, app/studio)" ON)
option(FRINGE_WERROR "Treat compiler warnings as errors" OFF)
option(FRINGE_NATIVE "Tune for this machine's CPU (-march=native)" OFF)
include(CTest)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(FringeHelpers)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Only the OpenCV modules that do not link Qt (never highgui, ccalib or cvv).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_package(Ceres 2 REQUIRED)
find_package(OpenCV 4 QUIET COMPONENTS structured_light phase_unwrapping)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(FringePCL REQUIRED COMPONENTS common kdtree search filters)

if(FRINGE_BUILD_GUI)
  # VTK's Qt module (Qt5 on Debian 12) is never requested: ui/vtk_view hosts VTK itself.
  find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets OpenGLWidgets Test)
  find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel CommonExecutionModel
               RenderingCore RenderingOpenGL2 InteractionStyle RenderingAnnotation
               RenderingFreeType FiltersSources IOGeometry)
endif()

add_subdirectory(core)
if(FRINGE_BUILD_GUI)
  add_subdirectory(ui)
endif()
add_subdirectory(app)
add_subdirectory(packaging)
if(BUILD_TESTING)
  add_subdirectory(tests)
  add_subdirectory(bench)
endif()

cmake_minimum_required(VERSION 3.21)
project(visp_active VERSION 0.3.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
include(GNUInstallDirs)

find_package(GSL REQUIRED) # its error handler: ViSP's SVD may run on GSL, which aborts by default
find_package(Eigen3 3.3 REQUIRED NO_MODULE) # header-only, inside the library's sources only (ViSP depends on it too)
find_package(VISP REQUIRED COMPONENTS visp_core visp_visual_features visp_robot visp_detection visp_io visp_gui visp_vs)

option(BUILD_SHARED_LIBS "Build the libvisp_active_<module> libraries shared" OFF)
# The tests need GoogleTest; they are built by default only when visp-active is the top-level project.
option(VISP_ACTIVE_BUILD_TESTS "Build the C++ tests (ctest) and the benchmark drivers" ${PROJECT_IS_TOP_LEVEL})
option(VISP_ACTIVE_BUILD_PYTHON "Build the pybind11 module" OFF)

# The modules of visp_active/ (its CMakeLists.txt says what each holds), in dependency order.
set(VISP_ACTIVE_MODULES core recording robots vision simulation)
# Link only the libraries a target's own code calls: ViSP's imported targets list every library of
# the module they come from (visp_core brings OpenCV's highgui, calib3d, features2d), which
# --as-needed keeps out of our DT_NEEDED.
set(as_needed $<$<CXX_COMPILER_ID:GNU,Clang>:LINKER:--as-needed>)
add_subdirectory(visp_active)
add_subdirectory(examples/demo)

if(VISP_ACTIVE_BUILD_PYTHON OR SKBUILD)
  add_subdirectory(python)
endif()

if(VISP_ACTIVE_BUILD_TESTS AND NOT SKBUILD)
  enable_testing()
  add_subdirectory(tests/cpp)
  add_subdirectory(benchmarks/micro)
endif()

# A standalone ViSP application using visp-active, built against an installed visp-active:
#   cmake -S examples/servo-camera -B build/servo-camera -DCMAKE_PREFIX_PATH=<visp-active prefix>
cmake_minimum_required(VERSION 3.16)
project(servo_camera LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)

find_package(visp_active 0.1 REQUIRED)

add_executable(servo-camera main.cpp)
target_link_libraries(servo-camera PRIVATE visp_active::visp_active)

# A standalone ViSP application using visp-active's controller alone, built against an installed visp-active:
#   cmake -S examples/servo-camera -B build/servo-camera -DCMAKE_PREFIX_PATH=<visp-active prefix>
cmake_minimum_required(VERSION 3.16)
project(servo_camera LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)

find_package(visp_active 0.3 REQUIRED COMPONENTS core recording) # ActiveServo, and SequenceRecorder for --record
find_package(VISP REQUIRED COMPONENTS visp_robot)      # the application's own robot: vpSimulatorCamera

add_executable(servo-camera main.cpp)
target_link_libraries(servo-camera PRIVATE visp_active::core visp_active::recording visp_robot)

# A standalone ViSP application using visp-active's controller and its Viper 850, built against an
# installed visp-active:
#   cmake -S examples/servo-viper850 -B build/servo-viper850 -DCMAKE_PREFIX_PATH=<visp-active prefix>
cmake_minimum_required(VERSION 3.16)
project(servo_viper850 LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)

find_package(visp_active 0.3 REQUIRED COMPONENTS core robots)

add_executable(servo-viper850 main.cpp)
target_link_libraries(servo-viper850 PRIVATE visp_active::core visp_active::robots)

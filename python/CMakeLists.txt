# The Python package: one extension module per library module, each linking only its own (a
# geometric study never loads ViSP's detection and io libraries), and the libraries themselves,
# shared, beside them in visp_active/ (RPATH $ORIGIN).
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

function(visp_active_add_extension name)
  cmake_parse_arguments(E "" "" "SOURCES;LINK" ${ARGN})
  pybind11_add_module(_${name} ${E_SOURCES})
  target_include_directories(_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(_${name} PRIVATE ${E_LINK})
  target_link_options(_${name} PRIVATE ${as_needed})
  set_target_properties(_${name} PROPERTIES INSTALL_RPATH "$ORIGIN")
  install(TARGETS _${name} LIBRARY DESTINATION visp_active COMPONENT python)
endfunction()

file(GLOB core_bindings CONFIGURE_DEPENDS src/core/*.cpp)
file(GLOB recording_bindings CONFIGURE_DEPENDS src/recording/*.cpp)
file(GLOB robots_bindings CONFIGURE_DEPENDS src/robots/*.cpp)
file(GLOB vision_bindings CONFIGURE_DEPENDS src/vision/*.cpp)
file(GLOB simulation_bindings CONFIGURE_DEPENDS src/simulation/*.cpp)
visp_active_add_extension(core SOURCES ${core_bindings} LINK visp_active::core)
visp_active_add_extension(recording SOURCES ${recording_bindings} LINK visp_active::recording)
visp_active_add_extension(robots SOURCES ${robots_bindings} LINK visp_active::robots)
visp_active_add_extension(vision SOURCES ${vision_bindings} LINK visp_active::vision)
visp_active_add_extension(simulation SOURCES ${simulation_bindings} LINK visp_active::simulation)
visp_active_add_extension(bench SOURCES src/bench/module.cpp ${PROJECT_SOURCE_DIR}/benchmarks/micro/StepBenchmarks.cpp
                          LINK visp_active::simulation visp_vs visp_robot)
target_include_directories(_bench PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks/micro)

foreach(module ${VISP_ACTIVE_MODULES})
  set_target_properties(visp_active_${module} PROPERTIES INSTALL_RPATH "$ORIGIN")
  install(TARGETS visp_active_${module} LIBRARY DESTINATION visp_active COMPONENT python)
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/data/tag36h11_0.png ${PROJECT_SOURCE_DIR}/data/paper.toml
              ${PROJECT_SOURCE_DIR}/data/batch-example.toml
        DESTINATION visp_active/data COMPONENT python)

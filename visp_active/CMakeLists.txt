# The library, in five modules as ViSP has them: each a folder, a target visp_active::<module> and a
# component of the installed package. Dependencies go downwards only:
#   core        the method (observer, laws (3) and (4), active term, switching, ActiveServo):
#               visp_core, visp_visual_features; no file I/O
#   recording   the recording format (Sequence, SequenceRecorder): core
#   robots      the Robot interface, FreeCamera, ArmRobot, Viper850Robot, Afma6Robot: core, visp_robot
#   vision      TagScene, TagDetector, TagTracker, ImageSensor, SequenceReplay: core, recording, visp_detection, visp_io
#   simulation  Scenario, GeometricSensor, CaseSimulation, CaseMetrics: core, recording, robots
# Static by default, shared with -DBUILD_SHARED_LIBS=ON (the Python wheel ships them shared).
function(visp_active_add_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target visp_active_${name})
  add_library(${target} ${M_SOURCES})
  add_library(visp_active::${name} ALIAS ${target})
  # INSTALL_RPATH: a shared module finds the modules it needs beside it, so an application that links
  # only vision (whose RUNPATH covers its direct dependencies alone) finds core through it
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON INSTALL_RPATH "$ORIGIN")
  if(NOT SKBUILD) # a wheel holds no symbolic links: one file per library there, versioned elsewhere
    set_target_properties(${target} PROPERTIES VERSION ${PROJECT_VERSION}
                          SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  endif()
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${M_PUBLIC} PRIVATE ${M_PRIVATE})
  target_link_options(${target} PRIVATE ${as_needed})
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  install(TARGETS ${target} EXPORT visp_active_${name}Targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT dev)
  install(DIRECTORY ${name}/include/visp_active/${name} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/visp_active
          COMPONENT dev)
  install(EXPORT visp_active_${name}Targets NAMESPACE visp_active:: DESTINATION ${config_dir} COMPONENT dev)
endfunction()

set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/visp_active)

visp_active_add_module(core
  SOURCES
    core/src/ActivationCriterion.cpp core/src/ActiveCost.cpp core/src/ActiveServo.cpp core/src/AlignmentTask.cpp core/src/CameraSettings.cpp
    core/src/Checks.cpp core/src/ExclusiveUse.cpp core/src/FeatureSensor.cpp core/src/InteractionMatrix.cpp
    core/src/MotionLimits.cpp core/src/NormTask.cpp core/src/Observer.cpp core/src/SecondOrderIbvs.cpp
    core/src/ServoSettings.cpp core/src/SfmModel.cpp core/src/SwitchingPhases.cpp core/src/TargetPoints.cpp
    core/src/TwistProjection.cpp core/src/OrbitExcitation.cpp
  PUBLIC visp_core visp_visual_features
  # GSL: its error handler (ViSP's SVD may run on GSL, which aborts by default). Eigen is header-only
  # and used in the .cpp files only: nothing of it reaches the installed interface.
  PRIVATE GSL::gsl $<BUILD_INTERFACE:Eigen3::Eigen>)
# What only the library's modules, the bindings and the tests use (the argument checks, the thread
# guard, the square target's corners): in the build tree, never installed nor included by a public
# header (tests/cpp/installed_headers.txt lists what is installed, and why).
target_include_directories(visp_active_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/internal>)

visp_active_add_module(recording
  SOURCES recording/src/Sequence.cpp recording/src/SequenceFiles.cpp recording/src/SequenceRecorder.cpp
          recording/src/CsvReader.cpp recording/src/ImageHeader.cpp recording/src/RecordingFile.cpp recording/src/TomlReader.cpp
  PUBLIC visp_active_core visp_core)
# the writer of a recording's files (NewFile.h), for vision's image frames too: in the build tree only
target_include_directories(visp_active_recording PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/recording/internal>)

visp_active_add_module(robots
  SOURCES robots/src/Robot.cpp robots/src/FreeCamera.cpp robots/src/ArmRobot.cpp robots/src/Viper850Robot.cpp robots/src/Afma6Robot.cpp
  PUBLIC visp_active_core visp_robot)

visp_active_add_module(vision
  SOURCES vision/src/TagScene.cpp vision/src/TagDetector.cpp vision/src/TagTracker.cpp vision/src/ImageSensor.cpp
          vision/src/SequenceReplay.cpp
  PUBLIC visp_active_core visp_active_recording visp_detection PRIVATE visp_io)

visp_active_add_module(simulation
  SOURCES simulation/src/Scenario.cpp simulation/src/GeometricSensor.cpp simulation/src/CaseSimulation.cpp
          simulation/src/CaseMetrics.cpp
  PUBLIC visp_active_core visp_active_recording visp_active_robots)

# For C++ users: cmake --install <build> --prefix <prefix>; then
#   find_package(visp_active 0.3 REQUIRED COMPONENTS core)   # visp_active::core alone
#   find_package(visp_active 0.3 REQUIRED)                   # every module
include(CMakePackageConfigHelpers)
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/visp_activeConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/visp_activeConfig.cmake INSTALL_DESTINATION ${config_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/visp_activeConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/visp_activeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/visp_activeConfigVersion.cmake
        DESTINATION ${config_dir} COMPONENT dev)

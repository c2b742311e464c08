# The library: static by default, shared with -DBUILD_SHARED_LIBS=ON.
add_library(visp_active
  src/ActivationCriterion.cpp
  src/ActiveCost.cpp
  src/ActiveServo.cpp
  src/AlignmentTask.cpp
  src/CaseMetrics.cpp
  src/CaseSimulation.cpp
  src/ExclusiveUse.cpp
  src/Checks.cpp
  src/FeatureSensor.cpp
  src/FreeCamera.cpp
  src/InteractionMatrix.cpp
  src/MotionLimits.cpp
  src/NormTask.cpp
  src/Observer.cpp
  src/Robot.cpp
  src/Scenario.cpp
  src/SecondOrderIbvs.cpp
  src/ServoSettings.cpp
  src/SfmModel.cpp
  src/SwitchingPhases.cpp
  src/TagDetector.cpp
  src/TagScene.cpp
  src/Viper850Robot.cpp
)
add_library(visp_active::visp_active ALIAS visp_active)
set_target_properties(visp_active PROPERTIES POSITION_INDEPENDENT_CODE ON VERSION ${PROJECT_VERSION}
                                             SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(visp_active PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(visp_active SYSTEM PUBLIC ${VISP_INCLUDE_DIRS})
# Eigen is used in the .cpp files only, header-only: nothing of it reaches the installed interface.
target_link_libraries(visp_active PUBLIC ${VISP_LIBRARIES} PRIVATE GSL::gsl $<BUILD_INTERFACE:Eigen3::Eigen>)
target_compile_options(visp_active PRIVATE -Wall -Wextra)

# For C++ users: cmake --install <build> --prefix <prefix>; then find_package(visp_active 0.1).
include(CMakePackageConfigHelpers)
set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/visp_active)
install(TARGETS visp_active EXPORT visp_activeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT dev)
install(DIRECTORY include/visp_active DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
install(EXPORT visp_activeTargets NAMESPACE visp_active:: DESTINATION ${config_dir} COMPONENT dev)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/visp_activeConfig.cmake
     "include(CMakeFindDependencyMacro)\nfind_dependency(VISP)\nfind_dependency(GSL)\ninclude(\${CMAKE_CURRENT_LIST_DIR}/visp_activeTargets.cmake)\n")
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/visp_activeConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/visp_activeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/visp_activeConfigVersion.cmake
        DESTINATION ${config_dir} COMPONENT dev)

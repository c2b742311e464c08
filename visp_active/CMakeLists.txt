add_library(visp_active STATIC
  src/ActivationCriterion.cpp
  src/ActiveCost.cpp
  src/AlignmentTask.cpp
  src/CaseSimulation.cpp
  src/FeatureSensor.cpp
  src/InteractionMatrix.cpp
  src/NormTask.cpp
  src/Observer.cpp
  src/Scenario.cpp
  src/SecondOrderIbvs.cpp
  src/SfmModel.cpp
  src/SwitchingPhases.cpp
  src/TagDetector.cpp
  src/TagScene.cpp
)
add_library(visp_active::visp_active ALIAS visp_active)
set_target_properties(visp_active PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(visp_active PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_include_directories(visp_active SYSTEM PUBLIC ${VISP_INCLUDE_DIRS})
target_link_libraries(visp_active PUBLIC ${VISP_LIBRARIES})
target_compile_options(visp_active PRIVATE -Wall -Wextra)

# For C++ users: cmake --install build --component dev; then find_package(visp_active).
include(GNUInstallDirs)
install(TARGETS visp_active EXPORT visp_activeTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(DIRECTORY include/visp_active DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
install(EXPORT visp_activeTargets NAMESPACE visp_active:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/visp_active
        COMPONENT dev)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/visp_activeConfig.cmake
     "include(CMakeFindDependencyMacro)\nfind_dependency(VISP)\ninclude(\${CMAKE_CURRENT_LIST_DIR}/visp_activeTargets.cmake)\n")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/visp_activeConfig.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/visp_active
        COMPONENT dev)

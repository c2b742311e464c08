add_executable(visp-active-demo visp_active_demo.cpp)
target_link_libraries(visp-active-demo PRIVATE visp_active::simulation visp_active::vision visp_gui visp_io)
target_compile_definitions(visp-active-demo PRIVATE VISP_ACTIVE_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
if(SKBUILD)
  # pip install: the program lands in the environment's bin/, the texture in its share/visp_active/,
  # the libraries in the package, site-packages/visp_active/
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter)
  set_target_properties(visp-active-demo PROPERTIES INSTALL_RPATH
    "$ORIGIN/../lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages/visp_active")
  install(TARGETS visp-active-demo RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR} COMPONENT python)
  install(FILES ${PROJECT_SOURCE_DIR}/data/tag36h11_0.png DESTINATION ${SKBUILD_DATA_DIR}/share/visp_active
          COMPONENT python)
else()
  include(GNUInstallDirs)
  set_target_properties(visp-active-demo PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  install(TARGETS visp-active-demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT dev)
  install(FILES ${PROJECT_SOURCE_DIR}/data/tag36h11_0.png DESTINATION ${CMAKE_INSTALL_DATADIR}/visp_active
          COMPONENT dev)
endif()

add_executable(visp-active-demo visp_active_demo.cpp)
target_link_libraries(visp-active-demo PRIVATE visp_active)
target_compile_definitions(visp-active-demo PRIVATE VISP_ACTIVE_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
if(SKBUILD)
  # pip install: the program lands in the environment's bin/, the texture in its share/visp_active/
  install(TARGETS visp-active-demo RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR} COMPONENT python)
  install(FILES ${PROJECT_SOURCE_DIR}/data/tag36h11_0.png DESTINATION ${SKBUILD_DATA_DIR}/share/visp_active
          COMPONENT python)
else()
  include(GNUInstallDirs)
  install(TARGETS visp-active-demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT dev)
  install(FILES ${PROJECT_SOURCE_DIR}/data/tag36h11_0.png DESTINATION ${CMAKE_INSTALL_DATADIR}/visp_active
          COMPONENT dev)
endif()

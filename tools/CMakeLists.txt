# One gflags program per file: tools/radiopt_<verb>.cc.
file(GLOB tool_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/radiopt_*.cc)
foreach(src IN LISTS tool_sources)
  get_filename_component(tool ${src} NAME_WE)
  add_executable(${tool} ${src})
  target_link_libraries(${tool} PRIVATE radiopt::radiopt gflags glog::glog)
  target_compile_definitions(${tool} PRIVATE
    RADIOPT_TESTDATA_DIR="${PROJECT_SOURCE_DIR}/testdata")
  install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

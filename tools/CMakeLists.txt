# One gflags program per file: tools/radiopt_<verb>.cc.
file(GLOB tool_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/radiopt_*.cc)
# Targets are named tool_<program> (radiopt_solve is also a stage library's
# name); the binaries keep the program's name.
set(RADIOPT_TOOL_TARGETS "" CACHE INTERNAL "")
foreach(src IN LISTS tool_sources)
  get_filename_component(tool ${src} NAME_WE)
  add_executable(tool_${tool} ${src})
  set_target_properties(tool_${tool} PROPERTIES OUTPUT_NAME ${tool})
  target_link_libraries(tool_${tool} PRIVATE radiopt::radiopt gflags glog::glog)
  # For the tools' shared headers (tools/flag_syntax.h).
  target_include_directories(tool_${tool} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(tool_${tool} PRIVATE
    RADIOPT_TESTDATA_DIR="${PROJECT_SOURCE_DIR}/testdata"
    RADIOPT_WEB_DIR="${PROJECT_SOURCE_DIR}/web")
  install(TARGETS tool_${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  set(RADIOPT_TOOL_TARGETS ${RADIOPT_TOOL_TARGETS} tool_${tool} CACHE INTERNAL "")
endforeach()

# gse: ground-support programs (host only, standard library allowed):
# replay, CAN monitor, calibration and template tools. Each tool is a folder.
if(NOT AARVIS_HOST_TOOLS)
  return()
endif()
foreach(tool png canmon template_tool replay calib_tool)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()

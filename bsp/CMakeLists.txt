# bsp: one folder per board (which HAL parts, devices, RT settings, config).
foreach(board host-sim arm64-mc)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${board}/CMakeLists.txt)
    add_subdirectory(${board})
  endif()
endforeach()

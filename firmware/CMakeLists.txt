# firmware: the flight application (60 Hz executive, detect/track pipeline,
# CAN ICD) and the ground-support programs (gse/).
foreach(part io icd calibration config executive gse)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()

add_executable(aarvis-fw app/main.cpp)
target_link_libraries(aarvis-fw PRIVATE aarvis::algo aarvis::hal)
target_compile_definitions(aarvis-fw PRIVATE AARVIS_VERSION="${PROJECT_VERSION}")
aarvis_flight_rules(aarvis-fw)

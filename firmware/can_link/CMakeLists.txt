# can_link: the executive's Link on CAN (README.md): executive reports ->
# aarvis::icd frames on a hal::CanBus, COMMAND frames -> validated commands.
# The one component of the firmware that knows the ICD's frames.
add_library(aarvis_can_link STATIC src/can_link.cpp)
add_library(aarvis::can_link ALIAS aarvis_can_link)
target_include_directories(aarvis_can_link PUBLIC include)
target_link_libraries(aarvis_can_link PUBLIC aarvis::executive aarvis::icd aarvis::hal)
aarvis_flight_rules(aarvis_can_link)


# Unit tests on a fake hal::CanBus (label unit: they run on aarch64 under qemu too).
if(AARVIS_BUILD_TESTS)
  aarvis_add_test(can_link_tests SOURCES test/can_link_test.cpp LIBS aarvis::can_link)
endif()

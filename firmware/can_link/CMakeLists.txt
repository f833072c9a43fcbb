# can_link: the executive's Link on a hal::CanBus: executive reports ->
# ICD frames (firmware/icd), COMMAND frames -> validated commands.
add_library(aarvis_can_link STATIC src/can_link.cpp)
add_library(aarvis::can_link ALIAS aarvis_can_link)
target_include_directories(aarvis_can_link PUBLIC include)
target_link_libraries(aarvis_can_link PUBLIC aarvis::executive aarvis::icd aarvis::hal)
aarvis_flight_rules(aarvis_can_link)

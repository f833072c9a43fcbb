# topology: wiring only. Owns one firmware instance's components (pipeline,
# CAN link, executive) and connects them to a board's hal::Board from the
# board configuration.
add_library(aarvis_topology STATIC src/topology.cpp)
add_library(aarvis::topology ALIAS aarvis_topology)
target_include_directories(aarvis_topology PUBLIC include)
target_link_libraries(aarvis_topology PUBLIC aarvis::pipeline aarvis::can_link aarvis::executive
                                              aarvis::config aarvis::config_mapping aarvis::io aarvis::pose aarvis::hal)
target_link_libraries(aarvis_topology PRIVATE aarvis::version)
aarvis_flight_rules(aarvis_topology)

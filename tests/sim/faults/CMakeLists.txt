# faults: the host-sim board's fault injection (docs/faults.md): a fault
# script, and decorators of hal::Camera, hal::CanBus and the executive's
# CycleWork that inject what the script says. COMMAND frames are forged with
# the ICD's encoder. Host-only code; nothing allocates after construction.
add_library(aarvis_sim_faults STATIC src/faults.cpp)
add_library(aarvis::sim_faults ALIAS aarvis_sim_faults)
target_include_directories(aarvis_sim_faults PUBLIC include)
target_link_libraries(aarvis_sim_faults PUBLIC aarvis::hal aarvis::io aarvis::executive aarvis::icd)
aarvis_host_rules(aarvis_sim_faults)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(sim_faults_tests SOURCES test/faults_test.cpp
                  LIBS aarvis::sim_faults aarvis::sim_board)
endif()

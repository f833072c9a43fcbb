# aarvis-template: ground tool for the detector's template bank: crop a
# template from a recorded frame at a ROI, check a bank directory (sizes,
# contrast, duplicates, scale coverage, detector acceptance and work bound),
# and run the detector on a frame with a bank. Host only.
add_executable(aarvis-template main.cpp model_command.cpp)
target_link_libraries(aarvis-template PRIVATE aarvis::io aarvis::detector aarvis::config aarvis_gse_png)
aarvis_host_rules(aarvis-template)

# The ground tools' package (aarvis-ground, docs/building.md).
install(TARGETS aarvis-template RUNTIME DESTINATION bin COMPONENT ground)

# aarvis-template: ground tool for the detector's template bank: crop a
# template from a recorded frame at a ROI, check a bank directory (sizes,
# contrast, duplicates, scale coverage, detector acceptance and work bound),
# and run the detector on a frame with a bank. Host only.
add_executable(aarvis-template main.cpp model_command.cpp)
target_link_libraries(aarvis-template PRIVATE aarvis::io aarvis::detector aarvis::config aarvis_gse_png)
aarvis_host_rules(aarvis-template)

# The ground tools' package (aarvis-ground, docs/building.md).
install(TARGETS aarvis-template RUNTIME DESTINATION bin COMPONENT ground)
aarvis_man_page(aarvis-template COMPONENTS ground
  SUMMARY "build and check aarvis template banks and drogue models"
  DESCRIPTION "aarvis-template crops drogue templates from frames, checks a template bank\nand measures the drogue model the detector and the scale fit use."
  DOCS "docs/templates.md, docs/drogue-model.md")

# Palette PNG writer of the ground tools (aarvis-replay's overlays,
# aarvis-template's drogue-model picture): stored deflate blocks, no zlib.
add_library(aarvis_gse_png STATIC png_writer.cpp)
target_include_directories(aarvis_gse_png PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
aarvis_host_rules(aarvis_gse_png)

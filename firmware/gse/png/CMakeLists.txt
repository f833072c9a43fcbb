# Palette PNG writer of the ground tools (aarvis-replay's overlays,
# aarvis-template's drogue-model picture): stored deflate blocks, no zlib.
add_library(aarvis_gse_png STATIC src/png_writer.cpp)
target_include_directories(aarvis_gse_png PUBLIC include)
aarvis_host_rules(aarvis_gse_png)

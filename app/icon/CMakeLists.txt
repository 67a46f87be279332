# The icon in the hicolor theme's PNG sizes, rendered from its SVG at build time (installed by
# cmake/LtlensInstall.cmake; the SVG itself goes to hicolor/scalable).
add_executable(ltlens-render-icon render_icon.cpp)
target_link_libraries(ltlens-render-icon PRIVATE Qt6::Gui Qt6::Svg)
ltlens_set_warnings(ltlens-render-icon)
set(icon_svg ${PROJECT_SOURCE_DIR}/resources/desktop/ltlens.svg)
set(icon_sizes 16 24 32 48 64 128 256)
set(icon_pngs)
foreach(size ${icon_sizes})
    list(APPEND icon_pngs ${PROJECT_BINARY_DIR}/icons/${size}x${size}/apps/ltlens.png)
endforeach()
add_custom_command(OUTPUT ${icon_pngs}
    COMMAND ltlens-render-icon ${icon_svg} ${PROJECT_BINARY_DIR}/icons ${icon_sizes}
    DEPENDS ltlens-render-icon ${icon_svg}
    COMMENT "Rendering the icon in ${icon_sizes} pixels")
add_custom_target(ltlens_icons ALL DEPENDS ${icon_pngs})

# ltlens_widgets: Qt6 Widgets + QCustomPlot views. No search logic lives here.
add_library(ltlens_widgets STATIC
    space_table_model.cpp
    space_table_model.h
    results_table_model.cpp
    results_table_model.h
    states_table_model.cpp
    states_table_model.h
    scene_view.cpp
    scene_view.h
    fspa_view.cpp
    fspa_view.h
    distribution_view.cpp
    distribution_view.h
    inspector_widget.cpp
    inspector_widget.h
    jobs_model.cpp
    jobs_model.h
    jobs_panel.cpp
    jobs_panel.h
    canonical_key_metatype.h
    canvas_view.cpp
    canvas_view.h
    colormap.cpp
    colormap.h
    colour_legend.cpp
    colour_legend.h
    label_wrap.cpp
    label_wrap.h
    lattice_layout.cpp
    lattice_layout.h
    lattice_view.cpp
    lattice_view.h
    search_tree.cpp
    search_tree.h
    search_tree_view.cpp
    search_tree_view.h
    zoom_pan.cpp
    zoom_pan.h
)
target_include_directories(ltlens_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ltlens_widgets PUBLIC ltlens_core Qt6::Widgets Qt6::PrintSupport Qt6::Svg
    QCustomPlotQt6::QCustomPlotQt6)
set_target_properties(ltlens_widgets PROPERTIES AUTOMOC ON)
ltlens_set_warnings(ltlens_widgets)

# ltlens_widgets: Qt6 Widgets + QCustomPlot views. No search logic lives here.
add_library(ltlens_widgets STATIC
    space_table_model.cpp
    space_table_model.h
)
target_include_directories(ltlens_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ltlens_widgets PUBLIC ltlens_core Qt6::Widgets Qt6::PrintSupport Qt6::Svg
    QCustomPlotQt6::QCustomPlotQt6)
set_target_properties(ltlens_widgets PROPERTIES AUTOMOC ON)
ltlens_set_warnings(ltlens_widgets)

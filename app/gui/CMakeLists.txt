add_executable(ltlens main.cpp main_window.cpp main_window.h)
target_link_libraries(ltlens PRIVATE ltlens_widgets ltlens_core Qt6::Widgets)
set_target_properties(ltlens PROPERTIES AUTOMOC ON)
ltlens_set_warnings(ltlens)

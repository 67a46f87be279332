# The explorer's window and the controller that drives the core; the test links the same library.
add_library(ltlens_gui STATIC
    main_window.cpp main_window.h
    search_controller.cpp search_controller.h
    experiment_panel.cpp experiment_panel.h
    run_compare_dialog.cpp run_compare_dialog.h
    run_document.cpp run_document.h
    run_summary.cpp run_summary.h
    states_panel.cpp states_panel.h
    runs_dialog.cpp runs_dialog.h
    store_follower.cpp store_follower.h
    screen_dialog.cpp screen_dialog.h
    train_target_dialog.cpp train_target_dialog.h
    table_items.cpp table_items.h
    latency_probe.cpp latency_probe.h
    event_wait.cpp event_wait.h)
target_include_directories(ltlens_gui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ltlens_gui PUBLIC ltlens_widgets ltlens_core Qt6::Widgets)
set_target_properties(ltlens_gui PROPERTIES AUTOMOC ON)
ltlens_set_warnings(ltlens_gui)

add_executable(ltlens main.cpp)
target_link_libraries(ltlens PRIVATE ltlens_gui)
# The window icon (the launcher's comes from the icon theme).
qt_add_resources(ltlens "icon" PREFIX "/" BASE ${PROJECT_SOURCE_DIR}/resources/desktop
    FILES ${PROJECT_SOURCE_DIR}/resources/desktop/ltlens.svg)
ltlens_set_warnings(ltlens)
install(TARGETS ltlens RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

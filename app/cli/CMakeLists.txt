add_executable(ltlens-cli main.cpp cmd_space.cpp cmd_canon.cpp cmd_run.cpp cmd_train.cpp cmd_bench.cpp cmd_bench_learners.cpp cmd_bench_env.cpp cmd_runs.cpp cmd_screen.cpp cmd_examples.cpp run_common.cpp
    stop_signals.cpp distributed.cpp)
target_link_libraries(ltlens-cli PRIVATE ltlens_cluster ltlens_core CLI11::CLI11)
ltlens_set_warnings(ltlens-cli)
install(TARGETS ltlens-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

find_package(benchmark REQUIRED)
add_executable(bench_logic bench_logic.cpp)
target_link_libraries(bench_logic PRIVATE ltlens_core benchmark::benchmark)
ltlens_set_warnings(bench_logic)

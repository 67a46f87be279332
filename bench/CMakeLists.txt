find_package(benchmark REQUIRED)
add_executable(bench_logic bench_logic.cpp)
target_link_libraries(bench_logic PRIVATE ltlens_core benchmark::benchmark)
ltlens_set_warnings(bench_logic)

add_executable(bench_ctf bench_ctf.cpp)
target_link_libraries(bench_ctf PRIVATE ltlens_core benchmark::benchmark)
target_compile_definitions(bench_ctf PRIVATE LTLENS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ltlens_set_warnings(bench_ctf)

# Widget repaint costs (offscreen); `bench_widgets --screenshots DIR` writes the docs' images.
add_executable(bench_widgets bench_widgets.cpp fake_landscape.h)
target_link_libraries(bench_widgets PRIVATE ltlens_widgets benchmark::benchmark)
ltlens_set_warnings(bench_widgets)

# The explorer's event-loop stall during a search and its cancel latency (no Google Benchmark:
# one long measurement each).
add_executable(bench_window bench_window.cpp)
target_link_libraries(bench_window PRIVATE ltlens_gui Qt6::Test)
target_compile_definitions(bench_window PRIVATE LTLENS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ltlens_set_warnings(bench_window)

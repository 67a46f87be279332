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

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

# The point-mass example built into a program and loaded as a plugin, side by side.
set(point_mass ${PROJECT_SOURCE_DIR}/examples/environments/point_mass/point_mass.cpp)
ltlens_add_environment(NAME bench_point_mass SOURCES ${point_mass})
add_executable(bench_plugin bench_plugin.cpp ${point_mass})
target_link_libraries(bench_plugin PRIVATE ltlens_core)
target_compile_definitions(bench_plugin PRIVATE
    LTLENS_BENCH_PLUGIN="$<TARGET_FILE:bench_point_mass>")
add_dependencies(bench_plugin bench_point_mass)
ltlens_set_warnings(bench_plugin)
ltlens_set_warnings(bench_point_mass)

# The generic finite-model path against capture-the-flag's factored product, side by side.
add_executable(bench_finite_path bench_finite_path.cpp)
target_link_libraries(bench_finite_path PRIVATE ltlens_core torch)
target_compile_definitions(bench_finite_path PRIVATE LTLENS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ltlens_set_warnings(bench_finite_path)

# Finite-MDP files at scale: reading 10^6 transitions and one exact candidate on 10^5 states.
add_executable(bench_finite_mdp bench_finite_mdp.cpp)
target_link_libraries(bench_finite_mdp PRIVATE ltlens_core)
ltlens_set_warnings(bench_finite_mdp)

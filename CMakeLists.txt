cmake_minimum_required(VERSION 3.25)
project(ltlens VERSION 0.1.0 DESCRIPTION "Explain RL policies with LTL formulas" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(LTLENS_WERROR "Treat warnings in ltlens code as errors" ON)
option(LTLENS_BUILD_TESTS "Build the test suite" ON)
option(LTLENS_BUILD_BENCH "Build the benchmarks" ON)
option(LTLENS_NATIVE "Optimise for this machine's CPU (-march=native)" ON)

# Every target must agree on Eigen's vector width (it changes object alignment), so the
# architecture flag is global, never per target.
if(LTLENS_NATIVE)
    add_compile_options(-march=native)
    # GCC 12 reports false maybe-uninitialized warnings inside its AVX-512 intrinsics (Eigen).
    add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
endif()

# Qt first: QCustomPlotQt6's config refers to Qt6 targets without finding them itself.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets Test Concurrent Sql PrintSupport Svg)
find_package(QCustomPlotQt6 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(box2d 2.4 REQUIRED)
find_package(Torch REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)

include(LtlensWarnings)

configure_file(core/util/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/ltlens/version.h @ONLY)

add_subdirectory(core)
add_subdirectory(widgets)
add_subdirectory(app)

if(LTLENS_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(LTLENS_BUILD_BENCH)
    add_subdirectory(bench)
endif()

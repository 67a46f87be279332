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
option(LTLENS_AVX2 "Use AVX2 and FMA (x86-64-v3) for Eigen's vectorised loops" ON)
option(LTLENS_FUZZ "Build only the libFuzzer targets of tests/fuzz (needs clang)" OFF)

# Every target must agree on Eigen's vector width (it changes object alignment), so the
# architecture flag is global, never per target. x86-64-v3 rather than -march=native: AVX-512
# code would not run under valgrind and triggers false GCC 12 warnings inside Eigen.
if(LTLENS_AVX2)
    add_compile_options(-march=x86-64-v3)
endif()

# The fuzz build needs neither Qt nor the programs: parsers, validator and their harnesses.
if(LTLENS_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        message(FATAL_ERROR "LTLENS_FUZZ needs clang (libFuzzer); use the fuzz preset")
    endif()
    find_package(Eigen3 3.4 REQUIRED NO_MODULE)
    find_package(Torch REQUIRED)
    find_package(nlohmann_json 3.10 REQUIRED)
    find_package(box2d 2.4 REQUIRED)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(nettle REQUIRED IMPORTED_TARGET nettle) # SHA-256 (core/util/sha256.cpp)
    include(LtlensWarnings)
    configure_file(core/util/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/ltlens/version.h @ONLY)
    enable_testing()
    add_subdirectory(tests/fuzz)
    return()
endif()

# Qt first: QCustomPlotQt6's config refers to Qt6 targets without finding them itself.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets Test Concurrent Sql PrintSupport Svg)
find_package(QCustomPlotQt6 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(box2d 2.4 REQUIRED)
find_package(Torch REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(SQLite3 3.31 REQUIRED)
# Nettle computes SHA-256 (run store keys, trusted policy files); it ships no CMake config,
# only a pkg-config file.
find_package(PkgConfig REQUIRED)
pkg_check_modules(nettle REQUIRED IMPORTED_TARGET nettle)
# Candidate evaluations over MPI (docs/cluster.md): with OpenMPI installed, ltlens-cli runs as a
# job of several ranks under mpirun or srun; without it, a job of one, as before. The C API only:
# the C++ bindings are deprecated.
option(LTLENS_MPI "Evaluate candidates over MPI when an MPI library is installed" ON)
if(LTLENS_MPI)
    set(MPI_CXX_SKIP_MPICXX ON)
    find_package(MPI COMPONENTS CXX)
endif()
# Python environments embed Debian's python3 (with its python3-numpy), not whichever python3
# comes first on PATH: the host must import what Debian installed.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 REQUIRED CONFIG)

include(LtlensWarnings)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

configure_file(core/util/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/ltlens/version.h @ONLY)

# The SDK: the public headers environment plugins build against (no Qt, no torch), and
# ltlens_add_environment, used in the tree exactly as installed.
add_library(ltlens_sdk INTERFACE)
add_library(ltlens::sdk ALIAS ltlens_sdk)
target_include_directories(ltlens_sdk INTERFACE
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(ltlens_sdk INTERFACE nlohmann_json::nlohmann_json)
set_target_properties(ltlens_sdk PROPERTIES EXPORT_NAME sdk)
include(LtlensEnvironment)

add_subdirectory(core)
add_subdirectory(widgets)
add_subdirectory(app)
include(LtlensInstall)

if(LTLENS_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(LTLENS_BUILD_BENCH)
    add_subdirectory(bench)
endif()

# cmake --install: the programs, the SDK's headers and find_package(ltlens CONFIG).
file(STRINGS include/ltlens/environment.h sdk_line REGEX "kSdkVersion = [0-9]+;")
string(REGEX MATCH "[0-9]+" LTLENS_SDK_VERSION "${sdk_line}")
set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/ltlens)
install(TARGETS ltlens_sdk EXPORT ltlensTargets)
install(DIRECTORY include/ltlens DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT ltlensTargets NAMESPACE ltlens:: DESTINATION ${config_dir})
configure_package_config_file(cmake/ltlensConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/ltlensConfig.cmake
    INSTALL_DESTINATION ${config_dir}
    PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ltlensConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ltlensConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/ltlensConfigVersion.cmake cmake/LtlensEnvironment.cmake
    DESTINATION ${config_dir})

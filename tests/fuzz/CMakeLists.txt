# libFuzzer targets (clang only; the fuzz preset). The code under test is compiled again with
# coverage instrumentation, ASan and UBSan; torch, Eigen and the standard library are not.
set(LTLENS_FUZZ_SECONDS 15 CACHE STRING "How long each fuzz test runs in ctest")
set(fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g)

set(core ${PROJECT_SOURCE_DIR}/core)
add_library(ltlens_fuzz_core STATIC
    ${core}/logic/predicate.cpp ${core}/logic/explanation.cpp ${core}/logic/formula.cpp
    ${core}/logic/printers.cpp ${core}/logic/parser.cpp ${core}/logic/space.cpp
    ${core}/automaton/fspa.cpp ${core}/automaton/reward.cpp
    ${core}/experiment/experiment.cpp ${core}/exec/seeding.cpp
    ${core}/env/ctf/map.cpp ${core}/env/ctf/ctf_model.cpp ${core}/env/ctf/ctf_simulator.cpp
    ${core}/env/ctf/observation.cpp ${core}/env/ctf/ctf_scene.cpp
    ${core}/env/ctf/ctf_environment.cpp ${core}/env/ctf/ctf_policy.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/no_exact_paths.cpp
    ${core}/env/registry.cpp ${core}/env/builtins.cpp
    ${core}/env/parking/parking.cpp ${core}/env/parking/parking_sim.cpp
    ${core}/env/parking/parking_environment.cpp ${core}/env/parking/parking_settings.cpp
    ${core}/env/navigation/navigation.cpp ${core}/env/navigation/navigation_sim.cpp
    ${core}/env/navigation/navigation_environment.cpp
    ${core}/env/finite_model_check.cpp ${core}/env/finite_mdp/finite_mdp_file.cpp
    ${core}/env/finite_mdp/finite_mdp_environment.cpp
    ${core}/env/python/wire.cpp ${core}/env/python/host_process.cpp
    ${core}/env/python/host_pool.cpp ${core}/env/python/python_simulator.cpp
    ${core}/env/python/python_environment.cpp ${core}/util/user_code_log.cpp
    ${core}/policy/torchscript_policy.cpp ${core}/policy/pickle_guard.cpp
    ${core}/policy/script_guard.cpp ${core}/policy/script_check.cpp
    ${core}/policy/forward_budget.cpp ${core}/policy/weights_policy.cpp
    ${core}/policy/policy_save.cpp ${core}/policy/table_script.cpp
    ${core}/policy/state_table.cpp
    ${core}/util/sha256.cpp ${core}/util/input_file.cpp
    ${core}/util/memory_limit.cpp ${core}/util/install_paths.cpp)
# clang 14 with libstdc++ 12 cannot compile LibTorch 1.13's IValue in C++20 (it instantiates
# std::vector<IValue>'s constexpr members before IValue is complete); the policy loader is kept
# free of C++20 and builds as C++17 here.
set_source_files_properties(${core}/policy/torchscript_policy.cpp ${core}/policy/script_check.cpp
    ${core}/policy/forward_budget.cpp ${core}/policy/policy_save.cpp ${core}/policy/table_script.cpp
    PROPERTIES COMPILE_OPTIONS -std=c++17)
target_include_directories(ltlens_fuzz_core PUBLIC ${core} ${PROJECT_SOURCE_DIR}/include
    ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(ltlens_fuzz_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS}
    PRIVATE torch box2d::box2d PkgConfig::nettle)
target_compile_options(ltlens_fuzz_core PRIVATE ${fuzz_flags})
ltlens_set_warnings(ltlens_fuzz_core)

foreach(target formula map experiment policy policy_archive weights_policy finite_mdp)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE ltlens_fuzz_core)
    target_compile_options(fuzz_${target} PRIVATE ${fuzz_flags})
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_compile_definitions(fuzz_${target} PRIVATE LTLENS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    ltlens_set_warnings(fuzz_${target})
    # New inputs go to the build tree; the seed corpus in the source tree stays as committed.
    set(found ${CMAKE_CURRENT_BINARY_DIR}/corpus/${target})
    file(MAKE_DIRECTORY ${found} ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
    add_test(NAME fuzz_${target}
        COMMAND fuzz_${target} -max_total_time=${LTLENS_FUZZ_SECONDS} -rss_limit_mb=4096
                -timeout=20 -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/
                ${found} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(fuzz_${target} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
# The policy harnesses include torch: C++17 (see above), torch linked. The weights-only format's
# harness needs no torch.
foreach(target policy policy_archive)
    target_link_libraries(fuzz_${target} PRIVATE torch)
    set_target_properties(fuzz_${target} PROPERTIES CXX_STANDARD 17)
endforeach()
# Whole archives reach memory errors inside LibTorch's reader (docs/errors.md): by hand only.
set_tests_properties(fuzz_policy_archive PROPERTIES LABELS fuzz-manual)
# torch keeps static allocations alive at exit; only the policy target needs leaks off.
set_tests_properties(fuzz_policy fuzz_policy_archive PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")

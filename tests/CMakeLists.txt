# One Qt Test executable per unit, registered with CTest. Sanitizer builds run far slower.
if(CMAKE_CXX_FLAGS MATCHES "sanitize")
    set(LTLENS_TEST_TIMEOUT 3600)
else()
    set(LTLENS_TEST_TIMEOUT 600)
endif()
# Every core and integration test, for the ThreadSanitizer preset, which builds only these (and
# the CLI they run): a list kept here cannot miss a test added later.
add_custom_target(ltlens_core_integration_tests)
function(ltlens_add_qtest name)
    cmake_parse_arguments(T "GUI" "LABEL" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${T_SOURCES})
    target_link_libraries(${name} PRIVATE Qt6::Test ${T_LIBS})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE
        LTLENS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        LTLENS_CLI_PATH="$<TARGET_FILE:ltlens-cli>")
    set_target_properties(${name} PROPERTIES AUTOMOC ON)
    ltlens_set_warnings(${name})
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen" TIMEOUT ${LTLENS_TEST_TIMEOUT})
    if(T_LABEL)
        set_tests_properties(${name} PROPERTIES LABELS ${T_LABEL})
    endif()
    if(T_LABEL STREQUAL "core" OR T_LABEL STREQUAL "integration")
        add_dependencies(ltlens_core_integration_tests ${name})
    endif()
endfunction()

foreach(unit explanation space parser printers fspa worker_pool experiment map ctf_model soft_vi
        ctf_product ctf_evaluator finite_product search exporters learners parking navigation
        plausible optimality_gap sampled_gap soft_kernels)
    ltlens_add_qtest(tst_${unit} SOURCES core/tst_${unit}.cpp LIBS ltlens_core LABEL core)
endforeach()

# A job of several ranks in one process: the protocol of ltlens_cluster over in-memory channels.
ltlens_add_qtest(tst_cluster SOURCES core/tst_cluster.cpp LIBS ltlens_cluster LABEL core)

ltlens_add_qtest(tst_run_store SOURCES core/tst_run_store.cpp LIBS ltlens_core SQLite::SQLite3
    LABEL core)

# Writes hand-made TorchScript modules, so it links torch itself.
ltlens_add_qtest(tst_policy_file SOURCES core/tst_policy_file.cpp LIBS ltlens_core torch LABEL core)

# End to end through ltlens-cli; writes a policy file with torch.
ltlens_add_qtest(tst_ctf_search SOURCES integration/tst_ctf_search.cpp LIBS ltlens_core torch
    LABEL integration)
add_dependencies(tst_ctf_search ltlens-cli)

# Parking: the evaluator on target rollouts, train-target, evaluate and search on small budgets.
ltlens_add_qtest(tst_parking_search SOURCES integration/tst_parking_search.cpp LIBS ltlens_core
    torch LABEL integration)
add_dependencies(tst_parking_search ltlens-cli)

# Navigation: the same for the navigation experiment, and the non-LTL goal-progress target.
ltlens_add_qtest(tst_navigation_search SOURCES integration/tst_navigation_search.cpp
    LIBS ltlens_core torch LABEL integration)
add_dependencies(tst_navigation_search ltlens-cli)

# Parking and navigation give the figures they gave before the environment registry.
ltlens_add_qtest(tst_builtin_figures SOURCES integration/tst_builtin_figures.cpp
    LIBS ltlens_core LABEL integration)

# Environment plugins: the point-mass example and plugins that are broken on purpose, built in
# the tree the way ltlens_add_environment builds them outside it.
ltlens_add_environment(NAME test_point_mass
    SOURCES ${PROJECT_SOURCE_DIR}/examples/environments/point_mass/point_mass.cpp)
ltlens_add_environment(NAME test_no_entry SOURCES data/plugins/no_entry.cpp)
ltlens_add_environment(NAME test_other_sdk SOURCES data/plugins/other_sdk.cpp)
ltlens_add_environment(NAME test_faulty SOURCES data/plugins/faulty.cpp)
ltlens_add_environment(NAME test_chain SOURCES data/plugins/chain.cpp)
foreach(plugin test_point_mass test_no_entry test_other_sdk test_faulty test_chain)
    ltlens_set_warnings(${plugin})
endforeach()
ltlens_add_qtest(tst_plugins SOURCES integration/tst_plugins.cpp LIBS ltlens_core SQLite::SQLite3
    LABEL integration)
target_compile_definitions(tst_plugins PRIVATE
    LTLENS_TEST_POINT_MASS="$<TARGET_FILE:test_point_mass>"
    LTLENS_TEST_NO_ENTRY="$<TARGET_FILE:test_no_entry>"
    LTLENS_TEST_OTHER_SDK="$<TARGET_FILE:test_other_sdk>"
    LTLENS_TEST_FAULTY="$<TARGET_FILE:test_faulty>"
    LTLENS_TEST_CHAIN="$<TARGET_FILE:test_chain>")
add_dependencies(tst_plugins ltlens-cli test_point_mass test_no_entry test_other_sdk test_faulty
    test_chain)

# Python environments: duck-typed classes, their hosts, and every way the user's code fails.
ltlens_add_qtest(tst_python_env SOURCES integration/tst_python_env.cpp LIBS ltlens_core
    SQLite::SQLite3 LABEL integration)
add_dependencies(tst_python_env ltlens-cli ltlens-pyhost)
# ... and the Python point mass scores like the C++ plugin it ports.
if(TARGET point_mass)
    ltlens_add_qtest(tst_python_point_mass SOURCES integration/tst_python_point_mass.cpp
        LIBS Qt6::Core LABEL integration)
    target_compile_definitions(tst_python_point_mass PRIVATE
        LTLENS_TEST_PLUGIN_DIR="$<TARGET_FILE_DIR:point_mass>")
    add_dependencies(tst_python_point_mass ltlens-cli ltlens-pyhost point_mass)
endif()

# Finite-MDP files: the format, its malformed files, table policies, the exact path end to end.
ltlens_add_qtest(tst_finite_mdp SOURCES integration/tst_finite_mdp.cpp LIBS ltlens_core
    LABEL integration)
add_dependencies(tst_finite_mdp ltlens-cli)

# The bundled FrozenLake and CliffWalking examples explain targets of ten formulas.
ltlens_add_qtest(tst_finite_examples SOURCES integration/tst_finite_examples.cpp LIBS ltlens_core
    LABEL integration)
add_dependencies(tst_finite_examples ltlens-cli)

# Formulas nested too deep through every entry point that reads one.
ltlens_add_qtest(tst_deep_input SOURCES integration/tst_deep_input.cpp LIBS ltlens_core
    SQLite::SQLite3 LABEL integration)
add_dependencies(tst_deep_input ltlens-cli)

# Hostile policies scripted with Debian's python3-torch: refused, and no file changes.
ltlens_add_qtest(tst_hostile_policy SOURCES integration/tst_hostile_policy.cpp LIBS ltlens_core
    LABEL integration)
add_dependencies(tst_hostile_policy ltlens-cli)

# Scripts policies with Debian's python3-torch and loads them in ltlens.
ltlens_add_qtest(tst_python_policy SOURCES integration/tst_python_policy.cpp LIBS ltlens_core
    LABEL integration)
add_dependencies(tst_python_policy ltlens-cli)

# The Python tools for finite MDPs (tools/export_finite_mdp.py, tools/export_tabular_policy.py)
# and the toy-text tables of examples/finite-mdp, as unittest scripts. Debian's interpreter, as
# in tst_python_policy: a python3 earlier on PATH may not have Debian's NumPy. They need no
# build output and no Gymnasium.
foreach(unit toy_text export_finite_mdp export_tabular_policy)
    add_test(NAME python_${unit}
        COMMAND /usr/bin/python3 -B ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${unit}.py)
    set_tests_properties(python_${unit} PROPERTIES LABELS tools TIMEOUT 300
        ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endforeach()

# FrozenLake exported and a Q-table converted with Debian's NumPy, explained by ltlens.
ltlens_add_qtest(tst_python_finite SOURCES integration/tst_python_finite.cpp LABEL integration)
add_dependencies(tst_python_finite ltlens-cli)

# Kills, interrupts and races ltlens-cli over one run store.
ltlens_add_qtest(tst_store_faults SOURCES integration/tst_store_faults.cpp LIBS ltlens_core
    SQLite::SQLite3 LABEL integration)
add_dependencies(tst_store_faults ltlens-cli)
# About 45 s in the dev build; the sanitizer builds run each search some 20 times slower.
set_tests_properties(tst_store_faults PROPERTIES TIMEOUT 3600)

# ltlens-cli under mpirun: three ranks against one, a killed worker, bad input on any rank. Not in
# the sanitizer builds: OpenMPI's own allocations and threads would be reported as ours.
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
    ltlens_add_qtest(tst_mpi SOURCES integration/tst_mpi.cpp LIBS ltlens_core SQLite::SQLite3
        LABEL integration)
    target_compile_definitions(tst_mpi PRIVATE LTLENS_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    add_dependencies(tst_mpi ltlens-cli)
    set_tests_properties(tst_mpi PROPERTIES TIMEOUT 1800 PROCESSORS 2)
endif()

ltlens_add_qtest(tst_cli SOURCES app/tst_cli.cpp LIBS ltlens_core LABEL app)
add_dependencies(tst_cli ltlens-cli)
ltlens_add_qtest(tst_space_table_model SOURCES widgets/tst_space_table_model.cpp
    LIBS ltlens_widgets LABEL widgets)
foreach(unit lattice_view search_tree distribution_view inspector_widget scene_view)
    ltlens_add_qtest(tst_${unit} SOURCES widgets/tst_${unit}.cpp LIBS ltlens_widgets LABEL widgets)
endforeach()
ltlens_add_qtest(tst_jobs_model SOURCES widgets/tst_jobs_model.cpp LIBS ltlens_widgets LABEL widgets)


# The SDK from outside the tree: each example plugin is built against a staged install of this
# build, then trains a target, searches and is shown by the explorer.
set(sdk_examples
    "point_mass|F(psi_goal) & G(!psi_obs)"
    "key_door|F(psi_goal) & G(!psi_lava)")
foreach(entry ${sdk_examples})
    string(REPLACE "|" ";" parts "${entry}")
    list(GET parts 0 example)
    list(GET parts 1 spec)
    add_test(NAME sdk_example_${example}
        COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sdk/example_plugin.sh ${PROJECT_BINARY_DIR}
                ${PROJECT_SOURCE_DIR} ${example} ${CMAKE_CURRENT_BINARY_DIR}/sdk_${example}
                "${spec}" "${spec}")
    set_tests_properties(sdk_example_${example} PROPERTIES LABELS integration TIMEOUT 900
        PROCESSORS 2)
endforeach()

# The Debian package, built with CPack, unpacked with dpkg -x and run from there (ltlens-cli on a
# bundled experiment and an example plugin, an offscreen screenshot, desktop-file-validate).
add_test(NAME package_deb
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/test_deb.sh ${PROJECT_BINARY_DIR})
set_tests_properties(package_deb PROPERTIES LABELS integration TIMEOUT 900 PROCESSORS 2)

# No code outside core/env/<name>/ and the list of built-ins names an environment.
add_test(NAME environment_names
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sdk/environment_names.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(environment_names PROPERTIES LABELS core)

# The explorer, with the example plugins among its environments.
ltlens_add_environment(NAME test_key_door
    SOURCES ${PROJECT_SOURCE_DIR}/examples/environments/key_door/key_door.cpp)
ltlens_set_warnings(test_key_door)
ltlens_add_qtest(tst_run_document SOURCES app/tst_run_document.cpp LIBS ltlens_gui LABEL app)
ltlens_add_qtest(tst_store_follower SOURCES app/tst_store_follower.cpp LIBS ltlens_gui LABEL app)
ltlens_add_qtest(tst_main_window SOURCES app/tst_main_window.cpp LIBS ltlens_gui LABEL app)
target_compile_definitions(tst_main_window PRIVATE LTLENS_GUI_PATH="$<TARGET_FILE:ltlens>"
    LTLENS_TEST_POINT_MASS="$<TARGET_FILE:test_point_mass>"
    LTLENS_TEST_KEY_DOOR="$<TARGET_FILE:test_key_door>")
add_dependencies(tst_main_window ltlens test_point_mass test_key_door)
# Its responsiveness check measures the event loop: no other test competes for the cores.
set_tests_properties(tst_main_window PROPERTIES RUN_SERIAL TRUE)

# ltlens_core: everything the method needs, without Qt. Only core/learn and core/policy
# sources may include torch, and never from a public header.
add_library(ltlens_core STATIC
    logic/predicate.cpp
    logic/explanation.cpp
    logic/formula.cpp
    logic/printers.cpp
    logic/parser.cpp
    logic/space.cpp
    automaton/fspa.cpp
    automaton/reward.cpp
    exec/seeding.cpp
    exec/worker_pool.cpp
    exec/allocator.cpp
    experiment/experiment.cpp
    env/ctf/map.cpp
    env/ctf/ctf_model.cpp
    env/ctf/ctf_simulator.cpp
    env/ctf/observation.cpp
    env/ctf/ctf_scene.cpp
    env/ctf/ctf_environment.cpp
    env/ctf/ctf_hooks.cpp
    env/ctf/ctf_learner_bench.cpp
    env/ctf/ctf_product.cpp
    env/ctf/ctf_episodes.cpp
    env/ctf/ctf_task.cpp
    env/ctf/ctf_setup.cpp
    env/ctf/ctf_training.cpp
    env/ctf/ctf_policy.cpp
    env/registry.cpp
    env/finite_model_check.cpp
    env/finite_mdp/finite_mdp_file.cpp
    env/finite_mdp/finite_mdp_environment.cpp
    env/builtins.cpp
    env/python/wire.cpp
    env/python/host_process.cpp
    env/python/host_pool.cpp
    env/python/python_simulator.cpp
    env/python/python_environment.cpp
    env/navigation/navigation.cpp
    env/navigation/navigation_sim.cpp
    env/navigation/navigation_environment.cpp
    env/parking/parking.cpp
    env/parking/parking_sim.cpp
    env/parking/parking_environment.cpp
    env/parking/parking_settings.cpp
    learn/fixed_point.cpp
    learn/soft_vi.cpp
    learn/soft_kernels.cpp
    learn/exact_product.cpp
    learn/finite_product.cpp
    learn/rl/gae.cpp
    learn/rl/feature_lookup.cpp
    learn/rl/gaussian_kl.cpp
    learn/rl/product_task.cpp
    learn/rl/learner.cpp
    learn/rl/training_report.cpp
    learn/rl/soft_vi_learner.cpp
    learn/rl/torch_nets.cpp
    learn/rl/ppo.cpp
    learn/rl/sac.cpp
    search/evaluation.cpp
    search/categorical.cpp
    search/local_search.cpp
    search/search_runner.cpp
    search/memory_estimate.cpp
    search/sampled_evaluator.cpp
    search/rollout_evaluator.cpp
    search/rollouts.cpp
    search/recorded_episodes.cpp
    search/exact_evaluator.cpp
    search/optimality_gap.cpp
    search/gap_problem.cpp
    search/branch_rollouts.cpp
    search/rollout_gap.cpp
    search/finite_setup.cpp
    search/screen.cpp
    search/train_target.cpp
    search/start_statistics.cpp
    search/replicate_statistics.cpp
    search/plausible_set.cpp
    search/racing.cpp
    search/step_benchmark.cpp
    search/run_setup.cpp
    search/learner_factory.cpp
    search/state_captions.cpp
    policy/torchscript_policy.cpp
    policy/pickle_guard.cpp
    policy/script_guard.cpp
    policy/script_check.cpp
    policy/forward_budget.cpp
    policy/weights_policy.cpp
    policy/policy_save.cpp
    policy/table_script.cpp
    policy/state_table.cpp
    store/csv.cpp
    store/exporters.cpp
    store/run_compare.cpp
    store/states_csv.cpp
    store/results_reader.cpp
    store/run_json.cpp
    store/run_store.cpp
    store/store_claims.cpp
    store/store_schema.cpp
    store/store_sql.cpp
    store/run_recorder.cpp
    run/run_pipeline.cpp
    util/atomic_file.cpp
    util/input_file.cpp
    util/install_paths.cpp
    util/memory_limit.cpp
    util/sha256.cpp
    util/user_code_log.cpp
)
target_include_directories(ltlens_core PUBLIC
    ${CMAKE_CURRENT_SOURCE_DIR}
    ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(ltlens_core PUBLIC ltlens_sdk Eigen3::Eigen nlohmann_json::nlohmann_json
    ${CMAKE_DL_LIBS} PRIVATE torch SQLite::SQLite3 box2d::box2d PkgConfig::nettle)

set_target_properties(ltlens_core PROPERTIES AUTOMOC OFF POSITION_INDEPENDENT_CODE ON)
# A program run from its build tree finds the bundled data in the sources it was built from.
set_source_files_properties(util/install_paths.cpp PROPERTIES
    COMPILE_DEFINITIONS "LTLENS_SOURCE_RESOURCES=\"${PROJECT_SOURCE_DIR}/resources\"")
# ... and the Python host of the build tree (an installed one is found next to the programs).
set_source_files_properties(env/python/host_process.cpp PROPERTIES
    COMPILE_DEFINITIONS "LTLENS_BUILD_PYHOST=\"${PROJECT_BINARY_DIR}/app/pyhost/ltlens-pyhost\"")
ltlens_set_warnings(ltlens_core)

# ltlens_cluster: a job of several ranks for the CLI (rank 0 hands candidates to the workers);
# MPI only in session_mpi.cpp, so everything else is built and tested without it too.
add_library(ltlens_cluster STATIC
    cluster/channel.cpp
    cluster/protocol.cpp
    cluster/input_bundle.cpp
    cluster/coordinator.cpp
    cluster/worker.cpp
    cluster/remote_evaluator.cpp)
target_link_libraries(ltlens_cluster PUBLIC ltlens_core)
if(MPI_CXX_FOUND)
    target_sources(ltlens_cluster PRIVATE cluster/session_mpi.cpp)
    target_link_libraries(ltlens_cluster PRIVATE MPI::MPI_CXX)
else()
    target_sources(ltlens_cluster PRIVATE cluster/session_none.cpp)
endif()
ltlens_set_warnings(ltlens_cluster)

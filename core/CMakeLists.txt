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
    env/registry.cpp
    env/builtins.cpp
    env/navigation/navigation.cpp
    env/navigation/navigation_sim.cpp
    env/navigation/navigation_environment.cpp
    env/parking/parking.cpp
    env/parking/parking_sim.cpp
    env/parking/parking_environment.cpp
    env/parking/parking_settings.cpp
    learn/fixed_point.cpp
    learn/soft_vi.cpp
    learn/ctf_product.cpp
    learn/rl/gae.cpp
    learn/rl/feature_lookup.cpp
    learn/rl/gaussian_kl.cpp
    learn/rl/ctf_task.cpp
    learn/rl/product_task.cpp
    learn/rl/soft_vi_learner.cpp
    learn/rl/torch_nets.cpp
    learn/rl/ppo.cpp
    learn/rl/sac.cpp
    search/categorical.cpp
    search/ctf_evaluator.cpp
    search/local_search.cpp
    search/search_runner.cpp
    search/ctf_setup.cpp
    search/memory_estimate.cpp
    search/ctf_training.cpp
    search/sampled_evaluator.cpp
    search/rollout_evaluator.cpp
    search/step_benchmark.cpp
    search/run_setup.cpp
    search/state_captions.cpp
    policy/torchscript_policy.cpp
    policy/ctf_table_policy.cpp
    policy/pickle_guard.cpp
    policy/script_guard.cpp
    policy/script_check.cpp
    policy/forward_budget.cpp
    policy/weights_policy.cpp
    policy/policy_save.cpp
    store/csv.cpp
    store/exporters.cpp
    store/states_csv.cpp
    store/results_reader.cpp
    store/run_json.cpp
    store/run_store.cpp
    store/store_claims.cpp
    store/store_schema.cpp
    store/store_sql.cpp
    store/run_recorder.cpp
    util/atomic_file.cpp
    util/input_file.cpp
    util/memory_limit.cpp
    util/sha256.cpp
)
target_include_directories(ltlens_core PUBLIC
    ${CMAKE_CURRENT_SOURCE_DIR}
    ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(ltlens_core PUBLIC ltlens_sdk Eigen3::Eigen nlohmann_json::nlohmann_json
    ${CMAKE_DL_LIBS} PRIVATE torch SQLite::SQLite3 box2d::box2d PkgConfig::nettle)

set_target_properties(ltlens_core PROPERTIES AUTOMOC OFF POSITION_INDEPENDENT_CODE ON)
ltlens_set_warnings(ltlens_core)

#!/usr/bin/env bash
# Outside its own folder core/env/<name>/ and the list of built-ins (core/env/builtins.cpp), no
# code names a built-in environment: everything else looks environments up in the registry.
# Capture-the-flag's exact model is not behind the registry yet; the files that still name it are
# listed here, and the list may only shrink.
# usage: environment_names.sh SOURCE_DIR
set -euo pipefail
cd "$1"
fail=0
for name in parking navigation; do
    hits=$(grep -rlE "\"$name\"|env/$name/|$name::" core app widgets --include='*.cpp' --include='*.h' |
           grep -vE "^core/env/$name/|^core/env/builtins.cpp$" || true)
    if [ -n "$hits" ]; then
        echo "these files name the environment '$name' outside core/env/$name/:" >&2
        echo "$hits" >&2
        fail=1
    fi
done
ctf_known=(
    app/cli/cmd_bench_learners.cpp app/cli/cmd_train.cpp app/gui/main_window.cpp
    core/env/builtins.cpp core/experiment/experiment.cpp core/experiment/experiment.h
    core/learn/ctf_product.cpp core/learn/ctf_product.h core/learn/rl/ctf_task.cpp
    core/learn/rl/ctf_task.h core/learn/rl/ppo.cpp core/learn/rl/rl_config.h
    core/learn/rl/soft_vi_learner.cpp core/policy/ctf_table_policy.cpp core/policy/policy_file.h
    core/policy/weights_policy.cpp core/policy/weights_policy.h core/search/ctf_evaluator.cpp
    core/search/ctf_evaluator.h core/search/ctf_setup.cpp core/search/ctf_setup.h
    core/search/ctf_training.cpp core/search/ctf_training.h core/search/memory_estimate.cpp
    core/search/memory_estimate.h core/search/run_setup.cpp core/search/run_setup.h
    core/search/state_captions.cpp widgets/distribution_view.cpp
)
while read -r file; do
    known=0
    for k in "${ctf_known[@]}"; do
        [ "$file" = "$k" ] && known=1
    done
    if [ $known -eq 0 ]; then
        echo "$file names capture-the-flag outside core/env/ctf/ (use the registry)" >&2
        fail=1
    fi
done < <(grep -rlE '"ctf"|env/ctf/|ctf::|Ctf[A-Z]' core app widgets --include='*.cpp' --include='*.h' |
         grep -v '^core/env/ctf/' | sort)
exit $fail

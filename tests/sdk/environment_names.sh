#!/usr/bin/env bash
# Outside its own folder core/env/<name>/ and the list of built-ins (core/env/builtins.cpp), no
# code names a built-in environment: everything else looks environments up in the registry.
# A name is its string ("ctf"), its folder (env/ctf/), its namespace (ctf::) or a type or function
# named after it (CtfModel, ParkingTask).
# usage: environment_names.sh SOURCE_DIR
set -euo pipefail
cd "$1"
fail=0
names=$(sed -n 's/^ *{"\([a-z_-]*\)", &.*/\1/p' core/env/builtins.cpp)
if [ -z "$names" ]; then
    echo "no built-in environments found in core/env/builtins.cpp" >&2
    exit 1
fi
for name in $names; do
    # finite-mdp: folder and namespace finite_mdp, types FiniteMdp...
    ident=${name//-/_}
    camel=$(sed -E 's/(^|_)([a-z])/\U\2/g' <<< "$ident")
    hits=$(grep -rlE "\"$name\"|env/$ident/|$ident::|$camel[A-Z]" core app widgets \
               --include='*.cpp' --include='*.h' |
           grep -vE "^core/env/$ident/|^core/env/builtins.cpp$" || true)
    if [ -n "$hits" ]; then
        echo "these files name the environment '$name' outside core/env/$ident/ (use the registry):" >&2
        echo "$hits" >&2
        fail=1
    fi
done
exit $fail

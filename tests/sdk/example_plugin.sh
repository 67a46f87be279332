#!/usr/bin/env bash
# Builds an example environment plugin against a staged `cmake --install` of this build, as a
# user would, outside the tree; then trains a target with it, runs a short search and takes a
# screenshot of the explorer. The commands after the install are the tutorial's
# (docs/environments/writing-an-environment.md).
# usage: example_plugin.sh BUILD_DIR SOURCE_DIR EXAMPLE WORK_DIR "SPEC" "SELECT"
set -euo pipefail
build=$1 src=$2 example=$3 work=$4 spec=$5 select=$6
rm -rf "$work"
mkdir -p "$work"
stage=$work/stage
cmake --install "$build" --prefix "$stage" > "$work/install.log"
test -f "$stage/include/ltlens/environment.h"
if grep -rlE '#include <(Q[A-Za-z]+|torch/)' "$stage/include/ltlens"; then
    echo "the SDK's headers include Qt or torch" >&2
    exit 1
fi
cp -r "$src/examples/environments/$example" "$work/$example"
cd "$work/$example"
export PATH=$stage/bin:$PATH

cmake -S . -B build -G Ninja -DCMAKE_PREFIX_PATH="$stage" -DCMAKE_BUILD_TYPE=Release
cmake --build build
export LTLENS_PLUGIN_PATH=$PWD/build
ltlens-cli train-target "$example.json" --spec "$spec" --out target.ltp --quiet
ltlens-cli search "$example.json" --policy target.ltp --threads 2 --out results --quiet
QT_QPA_PLATFORM=offscreen ltlens "$example.json" --policy target.ltp --select "$select" \
    --raise states --screenshot "$example.png"

test -s results/results.json
grep -q '"environment"' results/results.json
test -s "$example.png"
echo "$example: plugin built from the installed SDK, trained, searched, shown"

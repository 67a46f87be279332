#!/bin/sh
# Time from SIGTERM to exit for slow phases of ltlens-cli (the target is 2 s, docs/cli.md,
# "Stopping"). Usage: bench/stop_latency.sh [path/to/ltlens-cli] [seconds before the signal]
set -u
cli=${1:-build/dev/app/cli/ltlens-cli}
wait_before=${2:-1}
root=$(cd "$(dirname "$0")/.." && pwd)
paper="$root/resources/experiments/ctf_paper.json"
spec='F(psi_ba_rf) & G(!psi_ba_ra)'
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

measure() {
    name=$1
    shift
    "$@" >/dev/null 2>"$out/err" &
    pid=$!
    # Until main() has blocked the signals (loading LibTorch takes a while), then the wait.
    while [ -r "/proc/$pid/status" ]; do
        mask=$(awk '/^SigBlk:/ { print $2 }' "/proc/$pid/status")
        [ $((0x${mask:-0} & 0x4000)) -ne 0 ] && break
        sleep 0.05
    done
    sleep "$wait_before"
    start=$(date +%s.%N)
    kill -TERM "$pid" 2>/dev/null
    wait "$pid"
    status=$?
    end=$(date +%s.%N)
    printf '%-36s status %3d  %6.2f s after SIGTERM\n' "$name" "$status" \
        "$(echo "$end - $start" | bc)"
}

measure "search (paper)" "$cli" search "$paper" --out "$out/search" --no-store --quiet
measure "train-target ppo" "$cli" train-target "$paper" --learner ppo --spec "$spec" \
    --out "$out/p.pt" --quiet
measure "train-target ppo, 4 x 2048 network" "$cli" train-target "$paper" --learner ppo \
    --spec "$spec" --set 'learner.ppo.hidden=[2048,2048,2048,2048]' --out "$out/q.pt" --quiet
measure "train-target soft-vi" "$cli" train-target "$paper" --spec "$spec" --out "$out/s.pt"

#!/usr/bin/env python3
"""Seeded random capture-the-flag boards for the benchmarks (stdlib only).

Writes OUT/boardNN.txt (sizes 6x6 to 12x12, random obstacles and flags, red territory left, blue
right, as on the paper's board) and, per board, an experiment like the paper's without a target:
OUT/boardNN.json and OUT/boardNN_unused.json (the unused-predicates space).
    bench/ctf_random_boards.py OUT BOARDS PAPER_EXPERIMENT
"""
import json, os, random, sys
out, boards, paper = sys.argv[1], int(sys.argv[2]), sys.argv[3]
os.makedirs(out, exist_ok=True)
base = json.load(open(paper))

def connected(grid):
    free = [(r, c) for r, row in enumerate(grid) for c, v in enumerate(row) if v != 8]
    seen, todo = {free[0]}, [free[0]]
    while todo:
        r, c = todo.pop()
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            n = (r + dr, c + dc)
            if 0 <= n[0] < len(grid) and 0 <= n[1] < len(grid[0]) and n not in seen \
                    and grid[n[0]][n[1]] != 8:
                seen.add(n)
                todo.append(n)
    return len(seen) == len(free)

def board(rng):
    while True:
        h = rng.randint(6, 12)
        w = rng.choice((6, 8, 10, 12))
        # Red territory (1) on the left half, blue (0) on the right, as on the paper's board.
        grid = [[1 if c < w // 2 else 0 for c in range(w)] for _ in range(h)]
        for _ in range(rng.randint(1, max(1, h * w // 12))):
            r, c = rng.randrange(h), rng.randrange(w)
            for dr in range(rng.choice((1, 2))):
                for dc in range(rng.choice((1, 2))):
                    if r + dr < h and c + dc < w:
                        grid[r + dr][c + dc] = 8
        red = [(r, c) for r in range(h) for c in range(w // 2) if grid[r][c] != 8]
        blue = [(r, c) for r in range(h) for c in range(w // 2, w) if grid[r][c] != 8]
        if not red or not blue:
            continue
        rf, bf = rng.choice(red), rng.choice(blue)
        grid[rf[0]][rf[1]] = 7
        grid[bf[0]][bf[1]] = 6
        if connected(grid):
            return grid

rng = random.Random(20261218)
for b in range(boards):
    grid = board(rng)
    with open(f"{out}/board{b:02d}.txt", "w") as f:
        f.write("\n".join(" ".join(map(str, row)) for row in grid) + "\n")
    for unused in (False, True):
        ex = json.loads(json.dumps(base))
        ex["name"] = f"trust-board{b:02d}" + ("-unused" if unused else "")
        ex["environment"]["map"] = f"board{b:02d}.txt"
        ex["search"]["unused_predicates"] = unused
        del ex["target"]
        with open(f"{out}/board{b:02d}{'_unused' if unused else ''}.json", "w") as f:
            json.dump(ex, f, indent=1)

"""Per-state features of FrozenLake and CliffWalking for `tools/export_finite_mdp.py`.

As a features file (`--features examples/finite-mdp/features.py`) it gives `features(env)`,
which reads the map of the environment it is given: Gymnasium's FrozenLake (`env.desc`),
Gymnasium's CliffWalking (`env.shape`), or the dict of `toy_text.py` (`env["grid"]`). The
library functions `frozen_lake_features(rows)` and `cliff_walking_features(rows)` take the map.

States are `row * columns + column`, as in Gymnasium. Distances are Manhattan distances in
cells, the number of moves an agent needs on an open grid.
"""

import toy_text  # the CliffWalking map, for a Gymnasium environment (this folder is on the path)


def _cells(rows, letters):
    return [(r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch in letters]


def _distance(cells, r, c, default):
    return float(min((abs(r - cr) + abs(c - cc) for cr, cc in cells), default=default))


def grid_features(rows, hazard_letter, hazard_name, hazard_word, hazard_description):
    """at_goal, <hazard_name>, d_goal, d_hazard, row, col of a map of single-letter cells."""
    cols = len(rows[0])
    goals, hazards = _cells(rows, "G"), _cells(rows, hazard_letter)
    # Without a hazard the distance is the grid's span, farther than any cell can be.
    far = float(len(rows) + cols)

    def cell(s):
        return divmod(s, cols)

    return [
        ("at_goal", lambda s: float(rows[cell(s)[0]][cell(s)[1]] == "G"), "",
         "the agent is at the goal"),
        (hazard_name, lambda s: float(rows[cell(s)[0]][cell(s)[1]] == hazard_letter), "",
         hazard_description),
        ("d_goal", lambda s: _distance(goals, *cell(s), far), "cells",
         "Manhattan distance from the agent to the goal"),
        ("d_hazard", lambda s: _distance(hazards, *cell(s), far), "cells",
         f"Manhattan distance from the agent to the nearest {hazard_word} cell"),
        ("row", lambda s: float(cell(s)[0]), "cells", "the agent's row, 0 at the top"),
        ("col", lambda s: float(cell(s)[1]), "cells", "the agent's column, 0 at the left"),
    ]


def frozen_lake_features(rows):
    return grid_features(rows, "H", "in_hole", "hole", "the agent is in a hole")


def cliff_walking_features(rows=None):
    rows = rows or toy_text.cliff_walking()["grid"]["rows"]
    return grid_features(rows, "C", "on_cliff", "cliff", "the agent is on the cliff")


def _rows_of(env):
    """The map of a toy_text dict or of a Gymnasium FrozenLake or CliffWalking environment."""
    if isinstance(env, dict):
        return env["grid"]["rows"]
    if getattr(env, "desc", None) is not None:
        return ["".join(c.decode() if isinstance(c, bytes) else str(c) for c in row) for row in env.desc]
    if tuple(getattr(env, "shape", ())) == toy_text.CLIFF_SHAPE:
        return toy_text.cliff_walking()["grid"]["rows"]
    raise ValueError("features.py knows FrozenLake and CliffWalking maps only")


def features(env):
    rows = _rows_of(env)
    return cliff_walking_features(rows) if any("C" in row for row in rows) else frozen_lake_features(rows)

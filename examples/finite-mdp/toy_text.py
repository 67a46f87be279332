"""Gymnasium's FrozenLake and CliffWalking tables in plain Python, without Gymnasium.

Each function returns the dict that `tools/export_finite_mdp.py` takes (`write_table`, or a
`--table` file's `table()`): `P[s][a] = [(prob, next_state, reward, terminated), ...]` exactly as
Gymnasium builds it (same successors, order, probabilities, rewards and flags), Gymnasium's
initial distribution as `isd`, its time limit as `horizon`, the map as `grid`, each state's
(column, row) as `positions` and the actions' names in Gymnasium's order.

The rules follow Gymnasium 1.2.1 and later (`gymnasium/envs/toy_text/`). Gymnasium 1.2.0 and
earlier give each of the three slippery FrozenLake moves probability 1.0 / 3.0; 1.2.1 computes
the two perpendicular ones as (1 - 1/3) / 2, which is one unit in the last place larger
(0.33333333333333337). `success_rate` reproduces either: the older tables are this one's up to
that last bit.
"""

FROZEN_LAKE_MAPS = {
    "4x4": ["SFFF", "FHFH", "FFFH", "HFFG"],
    "8x8": ["SFFFFFFF", "FFFFFFFF", "FFFHFFFF", "FFFFFHFF",
            "FFFHFFFF", "FHHFFFHF", "FHFFHFHF", "FFFHFFFG"],
}
# FrozenLake-v1 (4x4) and FrozenLake8x8-v1 register these max_episode_steps.
FROZEN_LAKE_HORIZONS = {"4x4": 100, "8x8": 200}
FROZEN_LAKE_ACTIONS = ["left", "down", "right", "up"]
FROZEN_LAKE_ROLES = {"S": "territory-none", "F": "territory-none", "H": "hazard", "G": "goal"}
_LAKE_MOVES = [(0, -1), (1, 0), (0, 1), (-1, 0)]  # (row, col) of left, down, right, up

CLIFF_SHAPE = (4, 12)
CLIFF_START = 36  # row 3, column 0
CLIFF_GOAL = 47   # row 3, column 11
CLIFF_ACTIONS = ["up", "right", "down", "left"]
_CLIFF_MOVES = [(-1, 0), (0, 1), (1, 0), (0, -1)]  # (row, col) of up, right, down, left
# CliffWalking-v1 registers no time limit (an episode lasts until the goal). The model needs
# one; 200 is FrozenLake8x8's, some 15 times the 13 steps of the shortest path.
CLIFF_HORIZON = 200
CLIFF_ROLES = {"S": "territory-none", ".": "territory-none", "C": "hazard", "G": "goal"}


def _clamped(row, col, move, shape):
    """The cell a move leads to; a move into the border stays in place, as in Gymnasium."""
    r = min(max(row + move[0], 0), shape[0] - 1)
    c = min(max(col + move[1], 0), shape[1] - 1)
    return r, c


def _positions(shape):
    return [(s % shape[1], s // shape[1]) for s in range(shape[0] * shape[1])]


def _lake_outcome(rows, row, col, action, reward_schedule):
    """(next_state, reward, terminated) of one move; G and H end the episode."""
    r, c = _clamped(row, col, _LAKE_MOVES[action], (len(rows), len(rows[0])))
    letter = rows[r][c]
    reward = reward_schedule["GHF".index(letter if letter in "GH" else "F")]
    return r * len(rows[0]) + c, reward, letter in "GH"


def _lake_row(rows, row, col, action, is_slippery, success_rate, reward_schedule):
    if rows[row][col] in "GH":
        # Gymnasium gives the end states a terminated self-loop; the exporter drops it.
        return [(1.0, row * len(rows[0]) + col, 0, True)]
    if not is_slippery:
        return [(1.0, *_lake_outcome(rows, row, col, action, reward_schedule))]
    fail_rate = (1.0 - success_rate) / 2.0
    # The intended move and its two perpendicular neighbours, in Gymnasium's order a-1, a, a+1.
    return [(success_rate if b == action else fail_rate,
             *_lake_outcome(rows, row, col, b, reward_schedule))
            for b in ((action - 1) % 4, action, (action + 1) % 4)]


def frozen_lake(map_name="4x4", is_slippery=True, desc=None, success_rate=1.0 / 3.0,
                reward_schedule=(1, 0, 0)):
    """FrozenLake-v1 (map_name "4x4") or FrozenLake8x8-v1 ("8x8"); `desc` is a custom map
    (rows of S, F, H, G), whose time limit is FrozenLake-v1's. reward_schedule is
    (goal, hole, frozen), as in Gymnasium."""
    rows = list(desc) if desc is not None else FROZEN_LAKE_MAPS[map_name]
    shape = (len(rows), len(rows[0]))
    n_states = shape[0] * shape[1]
    P = {}
    for s in range(n_states):
        row, col = divmod(s, shape[1])
        P[s] = {a: _lake_row(rows, row, col, a, is_slippery, success_rate, reward_schedule)
                for a in range(4)}
    starts = [s for s in range(n_states) if rows[s // shape[1]][s % shape[1]] == "S"]
    isd = [1.0 / len(starts) if s in starts else 0.0 for s in range(n_states)]
    horizon = FROZEN_LAKE_HORIZONS[map_name] if desc is None else FROZEN_LAKE_HORIZONS["4x4"]
    name = "FrozenLake8x8-v1" if desc is None and map_name == "8x8" else "FrozenLake-v1"
    return {
        "P": P, "isd": isd, "n_states": n_states, "n_actions": 4, "horizon": horizon,
        "grid": {"rows": list(rows), "roles": dict(FROZEN_LAKE_ROLES)},
        "positions": _positions(shape), "action_names": list(FROZEN_LAKE_ACTIONS),
        "title": f"{name} ({'slippery' if is_slippery else 'not slippery'})",
        "description": ("Gymnasium's frozen lake: walk from S to the goal G without falling into "
                        "a hole H. " + ("Each move goes the intended way or to either side of it, "
                                        "a third each. " if is_slippery else "")
                        + f"An episode ends in a hole, at the goal or after {horizon} steps."),
    }


def _cliff_outcome(row, col, move, cliff_ends_episode):
    r, c = _clamped(row, col, _CLIFF_MOVES[move], CLIFF_SHAPE)
    state = r * CLIFF_SHAPE[1] + c
    if r == CLIFF_SHAPE[0] - 1 and 0 < c < CLIFF_SHAPE[1] - 1:
        # Gymnasium: the walker falls, goes back to the start, -100, the episode goes on.
        return (CLIFF_START, -100, False) if not cliff_ends_episode else (state, -100, True)
    return state, -1, state == CLIFF_GOAL


def _cliff_row(row, col, action, is_slippery, cliff_ends_episode):
    moves = [(action - 1) % 4, action, (action + 1) % 4] if is_slippery else [action]
    return [(1 / len(moves), *_cliff_outcome(row, col, m, cliff_ends_episode)) for m in moves]


def cliff_walking(is_slippery=False, cliff_ends_episode=False):
    """CliffWalking-v1 (CliffWalkingSlippery-v1 with is_slippery). Gymnasium computes rows for
    all 48 cells, the cliff and the goal included; the goal's rows, which no episode uses, are
    dropped by the exporter as a terminal state's. `cliff_ends_episode=True` is not Gymnasium:
    a fall stays on the cliff cell and ends the episode, so that a formula can name it."""
    n_states = CLIFF_SHAPE[0] * CLIFF_SHAPE[1]
    P = {}
    for s in range(n_states):
        row, col = divmod(s, CLIFF_SHAPE[1])
        P[s] = {a: _cliff_row(row, col, a, is_slippery, cliff_ends_episode) for a in range(4)}
    isd = [1.0 if s == CLIFF_START else 0.0 for s in range(n_states)]
    rows = ["." * 12, "." * 12, "." * 12, "S" + "C" * 10 + "G"]
    name = "CliffWalkingSlippery-v1" if is_slippery else "CliffWalking-v1"
    fall = ("ends the episode there" if cliff_ends_episode
            else "costs -100 in Gymnasium and puts the walker back at the start; the episode goes on")
    return {
        "P": P, "isd": isd, "n_states": n_states, "n_actions": 4, "horizon": CLIFF_HORIZON,
        "grid": {"rows": rows, "roles": dict(CLIFF_ROLES)},
        "positions": _positions(CLIFF_SHAPE), "action_names": list(CLIFF_ACTIONS),
        "title": name + (" (a fall ends the episode)" if cliff_ends_episode else ""),
        "description": ("Gymnasium's cliff walk: from S to G along a cliff C. A step onto the "
                        f"cliff {fall}. Only the goal ends an episode otherwise; Gymnasium sets "
                        f"no time limit, the model stops after {CLIFF_HORIZON} steps."),
    }

#!/usr/bin/env python3
"""Write a finite MDP for ltlens (docs/finite-mdp-format.md) from a Gymnasium toy-text table.

A toy-text environment's table `P[s][a] = [(prob, next_state, reward, terminated), ...]`, its
initial distribution and a time limit become one `.ltmdp` file, with per-state features that
you write in Python. Run it with Debian's `/usr/bin/python3` (it needs only NumPy).

From Gymnasium (on your machine; ltlens does not need Gymnasium):

    python3 tools/export_finite_mdp.py --gym FrozenLake8x8-v1 --features my_features.py \\
        --out frozenlake8x8.ltmdp

From a table written in Python, without Gymnasium (FILE.py defines `table()` returning a dict
with P, n_states, n_actions, initial (or isd), horizon and optionally grid, positions,
action_names, state_names, title, description, features):

    python3 tools/export_finite_mdp.py --table my_table.py --features my_features.py \\
        --out model.ltmdp

The features file defines `FEATURES = [(name, fn, unit, description), ...]` where fn(state) or
fn(state, env) returns a float, or a function `features(env)` returning such a list (env is
Gymnasium's `env.unwrapped`, or the dict `table()` returned).

As a library:

    import export_finite_mdp as ex
    ex.write_model("m.ltmdp", P, n_states, n_actions, isd, horizon,
                   [("at_goal", lambda s: float(s == 15), "", "the agent is at the goal")])
    model = ex.read_model("m.ltmdp")      # arrays and header, checked
    model.row(0, 1)                        # [(next, probability), ...]

Terminal states (those some transition with terminated=True enters) get empty rows: Gymnasium's
self-loops there are dropped. Within a row, entries with the same successor are merged (their
probabilities summed, in first-seen order) and entries of probability 0 are dropped, so a row
holds each successor once. Bad input is one line `FILE: field: problem` on stderr, exit
status 2, and no file is written.
"""

import argparse
import importlib.util
import inspect
import json
import math
import numbers
import os
import re
import sys
import tempfile
import traceback
from dataclasses import dataclass
from typing import List, Optional

import numpy as np

MAGIC = b"ltlens-finite-mdp 1\n"
MAGIC_PREFIX = b"ltlens-finite-mdp "
MAX_HEADER_BYTES = 16 * 1024 * 1024
SUM_TOLERANCE = 1e-9
FEATURE_NAME = re.compile(r"[A-Za-z0-9_]+\Z")

# The arrays in file order, with the format's dtype names and NumPy's little-endian codes.
ARRAY_DTYPES = {"row_start": "int64", "next": "int32", "probability": "float64",
                "initial_state": "int32", "initial_probability": "float64", "terminal": "uint8",
                "features": "float64", "position": "float64"}
NUMPY_CODES = {"int64": "<i8", "int32": "<i4", "float64": "<f8", "uint8": "u1"}
OPTIONAL_ARRAYS = ("position",)
OPTIONAL_FIELDS = ("action_names", "title", "description", "state_names", "grid")
TABLE_KEYS = {"P", "n_states", "n_actions", "initial", "isd", "horizon", "grid", "positions",
              "action_names", "state_names", "title", "description", "features"}

# Gymnasium's toy-text action orders, so that a model exported with --gym names its actions.
GYM_ACTION_NAMES = {
    "FrozenLakeEnv": ["left", "down", "right", "up"],
    "CliffWalkingEnv": ["up", "right", "down", "left"],
    "TaxiEnv": ["south", "north", "east", "west", "pickup", "dropoff"],
}
FROZEN_LAKE_ROLES = {"S": "territory-none", "F": "territory-none", "H": "hazard", "G": "goal"}


class InputError(ValueError):
    """A bad input: `field: problem`, or `source: field: problem` once the source is known."""

    def __init__(self, field: str, problem: str, source: Optional[str] = None):
        super().__init__(field, problem)
        self.field, self.problem, self.source = field, problem, source

    def __str__(self):
        line = f"{self.field}: {self.problem}"
        return f"{self.source}: {line}" if self.source else line


@dataclass
class FiniteMdp:
    """A finite MDP as the file holds it: the header's fields and the arrays."""
    header: dict
    row_start: np.ndarray
    next: np.ndarray
    probability: np.ndarray
    initial_state: np.ndarray
    initial_probability: np.ndarray
    terminal: np.ndarray
    features: np.ndarray          # [states, number of features]
    position: Optional[np.ndarray] = None  # [states, 2]: x, y

    @property
    def states(self) -> int:
        return self.header["states"]

    @property
    def actions(self) -> int:
        return self.header["actions"]

    @property
    def feature_names(self) -> List[str]:
        return [f["name"] for f in self.header["features"]]

    def row(self, state: int, action: int):
        """[(next, probability), ...] of (state, action)."""
        r = state * self.actions + action
        lo, hi = int(self.row_start[r]), int(self.row_start[r + 1])
        return [(int(n), float(p)) for n, p in zip(self.next[lo:hi], self.probability[lo:hi])]

    def arrays(self) -> dict:
        out = {name: getattr(self, name) for name in ARRAY_DTYPES}
        if self.position is None:
            del out["position"]
        return out


# ---------------------------------------------------------------------------------------------
# Checking the inputs

def _integer(value, field: str, minimum: int, maximum: Optional[int] = None) -> int:
    # bool is an int in Python, but True states or actions are a mistake, not a number.
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer)):
        raise InputError(field, f"expected an integer, got {type(value).__name__}")
    value = int(value)
    if value < minimum or (maximum is not None and value > maximum):
        upper = "" if maximum is None else f" and at most {maximum}"
        raise InputError(field, f"{value} must be at least {minimum}{upper}")
    return value


def _real(value, field: str, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        raise InputError(field, f"{what} must be a number, got {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value):
        raise InputError(field, f"{what} {value} is not a finite number")
    return value


def _probability(value, field: str) -> float:
    p = _real(value, field, "probability")
    if p < 0:
        raise InputError(field, f"probability {p!r} is negative")
    return p


def _successor(value, field: str, n_states: int) -> int:
    # -1 is the format's "the episode ends without a next state".
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer)):
        raise InputError(field, f"next state must be an integer, got {type(value).__name__}")
    if not -1 <= int(value) < n_states:
        raise InputError(field, f"next state {int(value)} is outside 0..{n_states - 1}")
    return int(value)


def _terminated(value, field: str) -> bool:
    if not isinstance(value, (bool, np.bool_, numbers.Integral, np.integer)):
        raise InputError(field, f"terminated must be true or false, got {type(value).__name__}")
    return bool(value)


def _indexed(container, index: int, field: str):
    try:
        return container[index]
    except (KeyError, IndexError, TypeError):
        raise InputError(field, "missing") from None


def _check_keys(container, count: int, field: str, what: str):
    """A dict or sequence indexed 0..count-1, nothing more (a longer table is the wrong one)."""
    if isinstance(container, dict):
        extra = [k for k in container if not (isinstance(k, (int, np.integer)) and 0 <= k < count)]
        if extra:
            raise InputError(field, f"{what} {extra[0]!r} is outside 0..{count - 1}")
    elif isinstance(container, (list, tuple)):
        if len(container) != count:
            raise InputError(field, f"has {len(container)} {what}s, expected {count}")
    else:
        raise InputError(field, f"expected a dict or a list, got {type(container).__name__}")


def _row_entries(table, s: int, a: int, n_states: int):
    """[(probability, next, terminated)] of P[s][a], each checked."""
    field = f"P[{s}][{a}]"
    entries = _indexed(_indexed(table, s, f"P[{s}]"), a, field)
    if not isinstance(entries, (list, tuple)):
        raise InputError(field, f"expected a list of (prob, next_state, reward, terminated), "
                                f"got {type(entries).__name__}")
    out = []
    for k, entry in enumerate(entries):
        f = f"{field}[{k}]"
        if not isinstance(entry, (list, tuple)) or len(entry) != 4:
            raise InputError(f, "expected (prob, next_state, reward, terminated)")
        out.append((_probability(entry[0], f), _successor(entry[1], f, n_states),
                    _terminated(entry[3], f), f))
    return out


def _all_entries(table, n_states: int, n_actions: int):
    _check_keys(table, n_states, "P", "state")
    rows = {}
    for s in range(n_states):
        _check_keys(_indexed(table, s, f"P[{s}]"), n_actions, f"P[{s}]", "action")
        for a in range(n_actions):
            rows[s, a] = _row_entries(table, s, a, n_states)
    return rows


def _terminal_states(rows) -> set:
    """States some transition of positive probability enters with terminated=True."""
    return {n for entries in rows.values() for p, n, done, _ in entries if done and p > 0 and n >= 0}


def _check_termination_agrees(rows, terminal: set):
    # The format ends an episode on arriving at a state, whatever the transition; a table that
    # enters the same state both ways cannot be written without changing its episodes.
    for (s, _), entries in rows.items():
        if s in terminal:
            continue
        for p, n, done, field in entries:
            if p > 0 and n in terminal and not done:
                raise InputError(field, f"enters state {n} with terminated=False, but another "
                                        f"transition into it has terminated=True")


def _merged_row(entries, field: str):
    """[(next, probability)]: one entry per successor in first-seen order, zeros dropped."""
    merged = {}
    for p, n, _, _ in entries:
        if p > 0:
            merged[n] = merged.get(n, 0.0) + p
    total = math.fsum(merged.values())
    if abs(total - 1.0) > SUM_TOLERANCE:
        raise InputError(field, f"probabilities sum to {total!r}, not 1 (within {SUM_TOLERANCE})")
    return list(merged.items())


def _rows_arrays(table, n_states: int, n_actions: int):
    """(row_start, next, probability, terminal) of the table, terminal rows empty."""
    rows = _all_entries(table, n_states, n_actions)
    terminal = _terminal_states(rows)
    _check_termination_agrees(rows, terminal)
    row_start, successors, probabilities = [0], [], []
    for s in range(n_states):
        for a in range(n_actions):
            if s not in terminal:
                for n, p in _merged_row(rows[s, a], f"P[{s}][{a}]"):
                    successors.append(n)
                    probabilities.append(p)
            row_start.append(len(successors))
    flags = np.zeros(n_states, dtype=np.uint8)
    flags[sorted(terminal)] = 1
    return (np.array(row_start, dtype=np.int64), np.array(successors, dtype=np.int32),
            np.array(probabilities, dtype=np.float64), flags)


def _initial_arrays(initial, n_states: int):
    """(states, probabilities) of the initial distribution: a length-S sequence or a dict."""
    if isinstance(initial, dict):
        items = sorted((_integer(k, "initial", 0, n_states - 1), v) for k, v in initial.items())
    else:
        values = list(np.asarray(initial).reshape(-1)) if isinstance(initial, np.ndarray) else initial
        if not isinstance(values, (list, tuple)) or len(values) != n_states:
            raise InputError("initial", f"expected {n_states} probabilities (one per state) or a dict")
        items = list(enumerate(values))
    pairs = [(s, _probability(v, f"initial[{s}]")) for s, v in items]
    pairs = [(s, p) for s, p in pairs if p > 0]
    total = math.fsum(p for _, p in pairs)
    if abs(total - 1.0) > SUM_TOLERANCE:
        raise InputError("initial", f"probabilities sum to {total!r}, not 1 (within {SUM_TOLERANCE})")
    return (np.array([s for s, _ in pairs], dtype=np.int32),
            np.array([p for _, p in pairs], dtype=np.float64))


def _takes_env(fn) -> bool:
    """fn(state, env) when it has two required positional parameters, else fn(state); a
    `lambda s, rows=rows:` closure has one."""
    try:
        params = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):
        return False
    kinds = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    required = [p for p in params if p.kind in kinds and p.default is inspect.Parameter.empty]
    return len(required) >= 2


def _one_line(e: BaseException) -> str:
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


def _feature_spec(item, k: int, seen: set):
    field = f"features[{k}]"
    if not isinstance(item, (list, tuple)) or not 2 <= len(item) <= 4:
        raise InputError(field, "expected (name, function, unit, description)")
    name, fn = item[0], item[1]
    if not isinstance(name, str) or not FEATURE_NAME.match(name):
        raise InputError(field, f"name {name!r} must be letters, digits and _")
    if name in seen:
        raise InputError(field, f"name {name!r} is used twice")
    if not callable(fn):
        raise InputError(f"{field} ({name})", "the second element must be a function of the state")
    spec = {"name": name}
    for key, value in zip(("unit", "description"), item[2:]):
        if value is not None and not isinstance(value, str):
            raise InputError(f"{field} ({name})", f"{key} must be a string")
        if value:
            spec[key] = value
    return spec, fn


def _feature_values(fn, field: str, n_states: int, env):
    takes_env = _takes_env(fn)
    values = np.empty(n_states, dtype=np.float64)
    for s in range(n_states):
        try:
            v = fn(s, env) if takes_env else fn(s)
        except Exception as e:  # the user's code: report it on one line, with the state
            raise InputError(field, f"state {s}: {_one_line(e)}") from None
        values[s] = _real(v, field, f"state {s}: value")
    return values


def evaluate_features(features, n_states: int, env=None):
    """(header entries, values [states, F]) of a list of (name, fn, unit, description)."""
    if not isinstance(features, (list, tuple)):
        raise InputError("features", f"expected a list, got {type(features).__name__}")
    specs, columns, seen = [], [], set()
    for k, item in enumerate(features):
        spec, fn = _feature_spec(item, k, seen)
        seen.add(spec["name"])
        specs.append(spec)
        columns.append(_feature_values(fn, f"features[{k}] ({spec['name']})", n_states, env))
    values = np.stack(columns, axis=1) if columns else np.zeros((n_states, 0))
    return specs, values


def _strings(values, count: int, field: str) -> List[str]:
    if not isinstance(values, (list, tuple)) or len(values) != count:
        raise InputError(field, f"expected {count} strings")
    for k, v in enumerate(values):
        if not isinstance(v, str):
            raise InputError(f"{field}[{k}]", f"expected a string, got {type(v).__name__}")
    return list(values)


def _text(value, field: str, one_line: bool) -> str:
    if not isinstance(value, str):
        raise InputError(field, f"expected a string, got {type(value).__name__}")
    if one_line and "\n" in value:
        raise InputError(field, "must be one line")
    return value


def _grid(grid) -> dict:
    if not isinstance(grid, dict) or set(grid) - {"rows", "roles"} or "rows" not in grid:
        raise InputError("grid", 'expected {"rows": [...], "roles": {...}}')
    rows = grid["rows"]
    if not isinstance(rows, (list, tuple)) or not rows:
        raise InputError("grid.rows", "expected a non-empty list of strings")
    for k, row in enumerate(rows):
        if not isinstance(row, str) or not row:
            raise InputError(f"grid.rows[{k}]", "expected a non-empty string")
    roles = grid.get("roles", {})
    if not isinstance(roles, dict):
        raise InputError("grid.roles", "expected an object from characters to roles")
    for char, role in roles.items():
        if not isinstance(char, str) or len(char) != 1 or not isinstance(role, str):
            raise InputError("grid.roles", f"{char!r}: expected one character and a role name")
    return {"rows": list(rows), "roles": dict(roles)}


def _positions(positions, n_states: int) -> np.ndarray:
    try:
        out = np.array(positions, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("positions", f"expected {n_states} (x, y) pairs") from None
    if out.shape != (n_states, 2):
        raise InputError("positions", f"expected {n_states} (x, y) pairs, got shape {out.shape}")
    bad = np.argwhere(~np.isfinite(out))
    if bad.size:
        raise InputError(f"positions[{bad[0][0]}]", "is not a finite number")
    return out


# ---------------------------------------------------------------------------------------------
# Building, encoding and decoding

def build_model(table, n_states, n_actions, initial, horizon, features, *, action_names=None,
                grid=None, positions=None, state_names=None, title=None, description=None,
                env=None) -> FiniteMdp:
    """The model of a toy-text table `P[s][a] = [(prob, next_state, reward, terminated)]`,
    checked; InputError names the first problem. `env` is passed to features fn(state, env)."""
    n_states = _integer(n_states, "n_states", 1, 2**31 - 1)
    n_actions = _integer(n_actions, "n_actions", 1, 2**31 - 1)
    horizon = _integer(horizon, "horizon", 1)
    row_start, successors, probabilities, terminal = _rows_arrays(table, n_states, n_actions)
    initial_state, initial_probability = _initial_arrays(initial, n_states)
    specs, values = evaluate_features(features, n_states, env)
    header = {"states": n_states, "actions": n_actions, "transitions": int(successors.size),
              "initial": int(initial_state.size), "horizon": horizon}
    if action_names is not None:
        header["action_names"] = _strings(action_names, n_actions, "action_names")
    header["features"] = specs
    if title is not None:
        header["title"] = _text(title, "title", one_line=True)
    if description is not None:
        header["description"] = _text(description, "description", one_line=False)
    if state_names is not None:
        header["state_names"] = _strings(state_names, n_states, "state_names")
    if grid is not None:
        header["grid"] = _grid(grid)
    return FiniteMdp(header, row_start, successors, probabilities, initial_state,
                     initial_probability, terminal, values,
                     None if positions is None else _positions(positions, n_states))


def encode(model: FiniteMdp) -> bytes:
    """The file's bytes: magic, header size, JSON header, arrays at 8-byte-aligned offsets."""
    layout, data = {}, bytearray()
    for name, values in model.arrays().items():
        data.extend(b"\0" * (-len(data) % 8))
        dtype = ARRAY_DTYPES[name]
        layout[name] = {"dtype": dtype, "count": int(values.size), "offset": len(data)}
        data.extend(np.ascontiguousarray(values, dtype=NUMPY_CODES[dtype]).tobytes())
    header = json.dumps({**model.header, "arrays": layout}, ensure_ascii=False).encode("utf-8")
    return MAGIC + b"%d\n" % len(header) + header + bytes(data)


def write_atomically(path: str, blob: bytes):
    """Writes next to `path` and renames over it, so a failure leaves no file and no old file
    changed."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, temporary = tempfile.mkstemp(dir=folder, prefix="." + os.path.basename(path) + ".")
    try:
        # mkstemp makes the file private; the model is a shareable file like any other output.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        with os.fdopen(fd, "wb") as f:
            f.write(blob)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise


def write_model(path, table, n_states, n_actions, initial, horizon, features, **optional) -> FiniteMdp:
    """Checks, builds and writes the model (optional: action_names, grid, positions,
    state_names, title, description, env); returns it. Nothing is written on an InputError."""
    model = build_model(table, n_states, n_actions, initial, horizon, features, **optional)
    write_atomically(path, encode(model))
    return model


def write_table(path, spec: dict, features=None, env=None) -> FiniteMdp:
    """write_model from a dict with the keys of a --table file's table() (P, n_states, n_actions,
    initial or isd, horizon, optional grid, positions, action_names, state_names, title,
    description, features). `features` overrides the dict's."""
    model = build_from_dict(spec, features, env)
    write_atomically(path, encode(model))
    return model


def build_from_dict(spec: dict, features=None, env=None) -> FiniteMdp:
    if not isinstance(spec, dict):
        raise InputError("table", f"table() must return a dict, got {type(spec).__name__}")
    unknown = sorted(set(spec) - TABLE_KEYS)
    if unknown:
        raise InputError("table", f"unknown key {unknown[0]!r} (known: {', '.join(sorted(TABLE_KEYS))})")
    for key in ("P", "n_states", "n_actions", "horizon"):
        if key not in spec:
            raise InputError(key, "missing required key")
    initial = spec.get("initial", spec.get("isd"))
    if initial is None:
        raise InputError("initial", "missing required key (initial or isd)")
    features = features if features is not None else spec.get("features")
    if features is None:
        raise InputError("features", "none given (a features file, or the table's features)")
    optional = {k: spec[k] for k in ("grid", "positions", "action_names", "state_names", "title",
                                     "description") if spec.get(k) is not None}
    return build_model(spec["P"], spec["n_states"], spec["n_actions"], initial, spec["horizon"],
                       features, env=spec if env is None else env, **optional)


def _parse_prefix(data: bytes):
    """(header object, data section) of a file's bytes."""
    if not data.startswith(MAGIC):
        if data.startswith(MAGIC_PREFIX):
            version = data[len(MAGIC_PREFIX):].split(b"\n", 1)[0][:20].decode("ascii", "replace")
            raise InputError("version", f"{version} is not known (this reader knows 1)")
        raise InputError("magic", "not a finite-MDP file (expected 'ltlens-finite-mdp 1')")
    line_end = data.find(b"\n", len(MAGIC), len(MAGIC) + 21)
    size_text = data[len(MAGIC):line_end] if line_end > 0 else b""
    if not size_text.isdigit():
        raise InputError("header size", "expected a decimal number on the second line")
    size = int(size_text)
    if size > MAX_HEADER_BYTES:
        raise InputError("header size", f"{size} bytes is more than {MAX_HEADER_BYTES}")
    start = line_end + 1
    if start + size > len(data):
        raise InputError("header size", f"{size} bytes, but the file ends after {len(data) - start}")
    try:
        header = json.loads(data[start:start + size].decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as e:
        raise InputError("header", f"invalid JSON ({_one_line(e)})") from None
    if not isinstance(header, dict):
        raise InputError("header", "expected a JSON object")
    return header, data[start + size:]


def _header_integer(header: dict, key: str, minimum: int) -> int:
    if key not in header:
        raise InputError(key, "missing required field")
    value = header[key]
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(key, "expected an integer")
    if value < minimum:
        raise InputError(key, f"{value} must be at least {minimum}")
    return value


def _header_features(header: dict) -> list:
    features = header.get("features")
    if not isinstance(features, list):
        raise InputError("features", "expected an array of {name, unit, description}")
    seen = set()
    for k, f in enumerate(features):
        if not isinstance(f, dict) or not isinstance(f.get("name"), str) or not FEATURE_NAME.match(f["name"]):
            raise InputError(f"features[{k}]", "expected {name: letters, digits and _}")
        if f["name"] in seen:
            raise InputError(f"features[{k}]", f"name {f['name']!r} is used twice")
        for key in ("unit", "description"):
            if key in f and not isinstance(f[key], str):
                raise InputError(f"features[{k}].{key}", "expected a string")
        seen.add(f["name"])
    return features


def _check_header_optional(header: dict, n_states: int, n_actions: int):
    if "action_names" in header:
        _strings(header["action_names"], n_actions, "action_names")
    if "state_names" in header:
        _strings(header["state_names"], n_states, "state_names")
    if "title" in header:
        _text(header["title"], "title", one_line=True)
    if "description" in header:
        _text(header["description"], "description", one_line=False)
    if "grid" in header:
        _grid(header["grid"])


def _expected_counts(header: dict, n_features: int) -> dict:
    s, a = header["states"], header["actions"]
    return {"row_start": s * a + 1, "next": header["transitions"], "probability": header["transitions"],
            "initial_state": header["initial"], "initial_probability": header["initial"],
            "terminal": s, "features": s * n_features, "position": 2 * s}


def _read_array(layout, name: str, count: int, body: bytes) -> np.ndarray:
    field = f"arrays.{name}"
    if not isinstance(layout, dict):
        raise InputError(field, "expected {dtype, count, offset}")
    if layout.get("dtype") != ARRAY_DTYPES[name]:
        raise InputError(f"{field}.dtype", f"expected {ARRAY_DTYPES[name]}, got {layout.get('dtype')!r}")
    if layout.get("count") != count or isinstance(layout.get("count"), bool):
        raise InputError(f"{field}.count", f"expected {count}, got {layout.get('count')!r}")
    offset = layout.get("offset")
    if isinstance(offset, bool) or not isinstance(offset, int) or offset < 0 or offset % 8:
        raise InputError(f"{field}.offset", f"{offset!r} is not a non-negative multiple of 8")
    dtype = np.dtype(NUMPY_CODES[ARRAY_DTYPES[name]])
    if offset + count * dtype.itemsize > len(body):
        raise InputError(f"{field}.offset", f"the array ends after the file ({len(body)} bytes of data)")
    return np.frombuffer(body, dtype=dtype, count=count, offset=offset).copy()


def _read_arrays(header: dict, body: bytes) -> dict:
    arrays = header.get("arrays")
    if not isinstance(arrays, dict):
        raise InputError("arrays", "expected an object")
    counts = _expected_counts(header, len(header["features"]))
    out = {}
    for name, count in counts.items():
        if name not in arrays:
            if name in OPTIONAL_ARRAYS:
                continue
            raise InputError(f"arrays.{name}", "missing required array")
        out[name] = _read_array(arrays[name], name, count, body)
    return out


def _first(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask)[0])


def _check_rows(a: dict, n_states: int, n_actions: int, transitions: int):
    row_start, successors, probability = a["row_start"], a["next"], a["probability"]
    if row_start[0] != 0 or row_start[-1] != transitions:
        raise InputError("row_start", f"must start at 0 and end at {transitions}")
    lengths = np.diff(row_start)
    if (lengths < 0).any():
        raise InputError(f"row_start[{_first(lengths < 0) + 1}]", "decreases")
    if ((successors < -1) | (successors >= n_states)).any():
        k = _first((successors < -1) | (successors >= n_states))
        raise InputError(f"next[{k}]", f"state {successors[k]} is outside -1..{n_states - 1}")
    if (~np.isfinite(probability) | (probability < 0)).any():
        k = _first(~np.isfinite(probability) | (probability < 0))
        raise InputError(f"probability[{k}]", f"{probability[k]!r} is not a probability")
    sums = np.bincount(np.repeat(np.arange(n_states * n_actions), lengths), weights=probability,
                       minlength=n_states * n_actions)
    bad = (lengths > 0) & (np.abs(sums - 1.0) > SUM_TOLERANCE)
    if bad.any():
        r = _first(bad)
        raise InputError(f"probability (state {r // n_actions}, action {r % n_actions})",
                         f"sums to {sums[r]!r}, not 1")
    empty = (lengths == 0).reshape(n_states, n_actions)
    terminal = a["terminal"]
    if (terminal > 1).any():
        raise InputError(f"terminal[{_first(terminal > 1)}]", "must be 0 or 1")
    wrong = np.where(terminal == 1, ~empty.all(axis=1), empty.any(axis=1))
    if wrong.any():
        s = _first(wrong)
        rule = "a terminal state's rows must be empty" if terminal[s] else "a row of a non-terminal state is empty"
        raise InputError(f"terminal[{s}]", rule)


def _check_initial(a: dict, n_states: int):
    states, probability = a["initial_state"], a["initial_probability"]
    if ((states < 0) | (states >= n_states)).any():
        k = _first((states < 0) | (states >= n_states))
        raise InputError(f"initial_state[{k}]", f"state {states[k]} is outside 0..{n_states - 1}")
    if np.unique(states).size != states.size:
        raise InputError("initial_state", "a state appears twice")
    if (~np.isfinite(probability) | (probability < 0)).any():
        k = _first(~np.isfinite(probability) | (probability < 0))
        raise InputError(f"initial_probability[{k}]", f"{probability[k]!r} is not a probability")
    if abs(math.fsum(probability) - 1.0) > SUM_TOLERANCE:
        raise InputError("initial_probability", f"sums to {math.fsum(probability)!r}, not 1")


def decode(data: bytes) -> FiniteMdp:
    """The model in a file's bytes, every field and array checked as ltlens checks them."""
    header, body = _parse_prefix(data)
    n_states = _header_integer(header, "states", 1)
    n_actions = _header_integer(header, "actions", 1)
    transitions = _header_integer(header, "transitions", 0)
    _header_integer(header, "initial", 1)
    _header_integer(header, "horizon", 1)
    n_features = len(_header_features(header))
    _check_header_optional(header, n_states, n_actions)
    a = _read_arrays(header, body)
    _check_rows(a, n_states, n_actions, transitions)
    _check_initial(a, n_states)
    if np.isnan(a["features"]).any():
        raise InputError(f"features[{_first(np.isnan(a['features']))}]", "is NaN")
    position = a.get("position")
    if position is not None and not np.isfinite(position).all():
        raise InputError(f"position[{_first(~np.isfinite(position))}]", "is not a finite number")
    fields = {k: v for k, v in header.items() if k != "arrays"}
    return FiniteMdp(fields, a["row_start"], a["next"], a["probability"], a["initial_state"],
                     a["initial_probability"], a["terminal"], a["features"].reshape(n_states, n_features),
                     None if position is None else position.reshape(n_states, 2))


def read_model(path: str) -> FiniteMdp:
    """The model in a .ltmdp file; InputError (with the path as its source) on a bad file."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise InputError("file", f"cannot read it ({e.strerror})", source=path) from None
    try:
        return decode(data)
    except InputError as e:
        e.source = path
        raise


# ---------------------------------------------------------------------------------------------
# The command line

def _error_location(e: BaseException, path: str) -> str:
    """'line N' of the deepest frame in `path`, so a mistake in the user's file says where."""
    lines = [fr.lineno for fr in traceback.extract_tb(e.__traceback__)
             if os.path.abspath(fr.filename) == os.path.abspath(path)]
    if isinstance(e, SyntaxError) and e.lineno and os.path.abspath(e.filename or "") == os.path.abspath(path):
        lines.append(e.lineno)
    return f"line {lines[-1]}" if lines else "python"


def load_python(path: str):
    """Runs the file as a module; its folder is importable while it loads, so that it can import
    its neighbours."""
    if not os.path.isfile(path):
        raise InputError("file", "no such file", source=path)
    name = "_ltlens_user_" + re.sub(r"\W", "_", os.path.abspath(path))
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    folder = os.path.dirname(os.path.abspath(path))
    sys.path.insert(0, folder)
    try:
        spec.loader.exec_module(module)
    except Exception as e:
        raise InputError(_error_location(e, path), _one_line(e), source=path) from None
    finally:
        sys.path.remove(folder)
    return module


def _call_user(fn, path: str, *args):
    try:
        return fn(*args)
    except InputError:
        raise
    except Exception as e:
        raise InputError(_error_location(e, path), _one_line(e), source=path) from None


def load_features(path: str, env):
    """FEATURES, or features(env), of a features file."""
    module = load_python(path)
    if callable(getattr(module, "features", None)):
        return _call_user(module.features, path, env)
    if hasattr(module, "FEATURES"):
        return module.FEATURES
    raise InputError("FEATURES", "the file defines neither FEATURES nor features(env)", source=path)


def load_table(path: str) -> dict:
    module = load_python(path)
    if not callable(getattr(module, "table", None)):
        raise InputError("table", "the file defines no function table()", source=path)
    return _call_user(module.table, path)


def _gym_layout(env, n_states: int) -> dict:
    """Grid and positions of FrozenLake (its `desc`) or CliffWalking (its shape and cliff)."""
    desc = getattr(env, "desc", None)
    if desc is not None:
        rows = ["".join(c.decode() if isinstance(c, bytes) else str(c) for c in row) for row in np.asarray(desc)]
        roles = FROZEN_LAKE_ROLES
    elif getattr(env, "_cliff", None) is not None and getattr(env, "shape", None) is not None:
        # CliffWalking's goal is its bottom-right cell (fixed in Gymnasium's step rule).
        cells = [["C" if c else "." for c in row] for row in np.asarray(env._cliff)]
        start = int(getattr(env, "start_state_index", (len(cells) - 1) * len(cells[0])))
        cells[start // len(cells[0])][start % len(cells[0])] = "S"
        cells[-1][-1] = "G"
        rows = ["".join(row) for row in cells]
        roles = {"S": "territory-none", ".": "territory-none", "C": "hazard", "G": "goal"}
    else:
        return {}
    if len(rows) * len(rows[0]) != n_states:
        return {}
    cols = len(rows[0])
    return {"grid": {"rows": rows, "roles": roles},
            "positions": [(s % cols, s // cols) for s in range(n_states)]}


def gym_table(env_id: str, kwargs: dict, horizon: Optional[int] = None) -> dict:
    """The table() dict of a Gymnasium toy-text environment, and the environment as "env"."""
    try:
        import gymnasium  # only on the user's machine: ltlens and its tests do without it
    except ImportError:
        raise InputError("gymnasium", "not installed (pip install gymnasium), or give --table",
                         source=env_id) from None
    try:
        env = gymnasium.make(env_id, **kwargs)
    except Exception as e:
        raise InputError("gymnasium.make", _one_line(e), source=env_id) from None
    u = env.unwrapped
    isd = getattr(u, "initial_state_distrib", None)
    isd = getattr(u, "isd", None) if isd is None else isd
    limit = getattr(getattr(env, "spec", None), "max_episode_steps", None)
    if horizon is None and limit is None:
        raise InputError("horizon", "the environment has no time limit; give --horizon N", source=env_id)
    n_states = int(u.observation_space.n)
    spec = {"P": u.P, "n_states": n_states, "n_actions": int(u.action_space.n), "initial": isd,
            "horizon": horizon or limit, "title": env_id, **_gym_layout(u, n_states)}
    names = GYM_ACTION_NAMES.get(type(u).__name__)
    if names is not None and len(names) == spec["n_actions"]:
        spec["action_names"] = names
    return {"spec": spec, "env": u}


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError("must be at least 1")
    return value


def _parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--gym", metavar="ENV_ID", help="a Gymnasium toy-text environment, e.g. FrozenLake8x8-v1")
    src.add_argument("--table", metavar="FILE.py", help="a Python file whose table() returns the model's dict")
    ap.add_argument("--gym-kwargs", default="{}", metavar="JSON",
                    help='keyword arguments of gymnasium.make, e.g. \'{"is_slippery": false}\'')
    ap.add_argument("--features", metavar="FILE.py",
                    help="FEATURES = [(name, fn, unit, description), ...] or features(env)")
    ap.add_argument("--out", required=True, metavar="F.ltmdp", help="the model file to write")
    ap.add_argument("--horizon", type=_positive_int, help="policy steps per episode at most (default: the time limit)")
    ap.add_argument("--title", help="one line for the explorer's experiment panel")
    return ap.parse_args(argv)


def _source_of(e: InputError, table_source: str, features_source: Optional[str]) -> str:
    if e.source:
        return e.source
    if features_source and e.field.startswith("features"):
        return features_source
    return table_source


def _export(a) -> FiniteMdp:
    if a.gym and not a.features:
        raise InputError("--features", "--gym needs a features file", source=a.gym)
    if a.gym:
        try:
            kwargs = json.loads(a.gym_kwargs)
        except ValueError as e:
            raise InputError("--gym-kwargs", f"invalid JSON ({_one_line(e)})", source=a.gym) from None
        if not isinstance(kwargs, dict):
            raise InputError("--gym-kwargs", "expected a JSON object", source=a.gym)
        loaded = gym_table(a.gym, kwargs, a.horizon)
        spec, env, source = loaded["spec"], loaded["env"], a.gym
    else:
        spec, source = load_table(a.table), a.table
        env = spec
        if isinstance(spec, dict) and a.horizon:
            spec = {**spec, "horizon": a.horizon}
    if not isinstance(spec, dict):
        raise InputError("table", f"table() must return a dict, got {type(spec).__name__}", source=source)
    if a.title:
        spec = {**spec, "title": a.title}
    features = load_features(a.features, env) if a.features else None
    try:
        return write_table(a.out, spec, features, env)
    except InputError as e:
        e.source = _source_of(e, source, a.features)
        raise


def main(argv=None) -> int:
    a = _parse_args(argv)
    try:
        model = _export(a)
    except InputError as e:
        print(str(e), file=sys.stderr)
        return 2
    except OSError as e:
        print(f"{a.out}: cannot write it ({e.strerror})", file=sys.stderr)
        return 2
    h = model.header
    print(f"wrote {a.out}: {h['states']} states ({int(model.terminal.sum())} terminal), {h['actions']} actions, "
          f"{h['transitions']} transitions, {len(h['features'])} features, horizon {h['horizon']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

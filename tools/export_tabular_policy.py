#!/usr/bin/env python3
"""Write a tabular policy of a finite MDP as an ltlens weights-only policy file.

The file (docs/policy-files.md, model kind `state-table`) holds the log-probabilities of every
state's actions, `[states, actions]` float32, and no code. The observation of a finite-MDP
state is its index, so the policy is a lookup. Run it with Debian's `/usr/bin/python3` (NumPy).

From a Q-table saved with numpy.save (pi = softmax(Q / T), per state):

    python3 tools/export_tabular_policy.py --q q.npy --temperature 0.1 --model frozenlake8x8.ltmdp \\
        --out policy.ltp

From a table of action probabilities (rows non-negative, summing to 1):

    python3 tools/export_tabular_policy.py --probabilities pi.npy --model m.ltmdp --out policy.ltp

`--model` checks the table's shape against the model's states and actions. As a library:

    import export_tabular_policy as tp
    tp.write_policy("policy.ltp", tp.from_q(Q, temperature=0.1), spec="F(psi_goal) & G(!psi_hole)")
    header, log_probabilities = tp.read_policy("policy.ltp")

Bad input is one line `FILE: field: problem` on stderr, exit status 2, and no file is written.
"""

import argparse
import json
import math
import os
import sys
from typing import Optional

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from export_finite_mdp import InputError, read_model, write_atomically  # noqa: E402

MAGIC = b"ltlens-policy 1\n"
# ltlens stores log-probabilities; log(0) = -inf is not a number it accepts, and e^-80 is
# already far below float32's resolution of a probability next to 1.
LOG_FLOOR = -80.0
ROW_TOLERANCE = 1e-6
MAX_ELEMENTS = 2**28  # the weights-only format's largest tensor
MAX_HEADER_BYTES = 1024 * 1024


def _table(values, field: str) -> np.ndarray:
    """A finite 2-D float64 array [states, actions]."""
    try:
        table = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(field, "expected a numeric array [states, actions]") from None
    if table.ndim != 2 or table.shape[0] < 1 or table.shape[1] < 1:
        raise InputError(field, f"expected a 2-D array [states, actions], got shape {tuple(table.shape)}")
    if table.size > MAX_ELEMENTS:
        raise InputError(field, f"{table.size} entries is more than a policy tensor holds ({MAX_ELEMENTS})")
    bad = np.argwhere(~np.isfinite(table))
    if bad.size:
        s, a = bad[0]
        raise InputError(f"{field}[{s}][{a}]", f"value {table[s, a]!r} is not a finite number")
    return table


def _floored(log_probabilities: np.ndarray) -> np.ndarray:
    return np.maximum(log_probabilities, LOG_FLOOR)


def from_q(q, temperature: float, field: str = "Q") -> np.ndarray:
    """log softmax(Q / T) per row, floored at LOG_FLOOR: [states, actions] float64."""
    if isinstance(temperature, bool) or not isinstance(temperature, (int, float, np.floating)) \
            or not math.isfinite(temperature) or temperature <= 0:
        raise InputError("temperature", f"{temperature!r} must be a positive number")
    with np.errstate(over="ignore"):  # reported below as one line, not as NumPy's warning
        z = _table(q, field) / float(temperature)
    if not np.isfinite(z).all():
        raise InputError("temperature", f"Q / {temperature!r} overflows; give a larger temperature")
    # Subtracting the row maximum keeps exp from overflowing (the log-sum-exp trick).
    z = z - z.max(axis=1, keepdims=True)
    return _floored(z - np.log(np.exp(z).sum(axis=1, keepdims=True)))


def from_probabilities(p, field: str = "P") -> np.ndarray:
    """log p per row (p checked: non-negative, rows sum to 1 within 1e-6), floored, then each
    row normalised in log space so that small rounding in the input does not carry over."""
    table = _table(p, field)
    negative = np.argwhere(table < 0)
    if negative.size:
        s, a = negative[0]
        raise InputError(f"{field}[{s}][{a}]", f"probability {table[s, a]!r} is negative")
    sums = table.sum(axis=1)
    bad = np.flatnonzero(np.abs(sums - 1.0) > ROW_TOLERANCE)
    if bad.size:
        raise InputError(f"{field}[{bad[0]}]", f"sums to {sums[bad[0]]!r}, not 1 (within {ROW_TOLERANCE})")
    with np.errstate(divide="ignore"):
        logs = np.log(table / sums[:, None])
    return _floored(logs)


def check_shape(table_shape, model_path: str, field: str = "Q"):
    """Refuses a table whose [states, actions] is not the model's."""
    model = read_model(model_path)
    expected = (model.states, model.actions)
    if tuple(table_shape) != expected:
        raise InputError(field, f"shape {tuple(table_shape)} does not match the model {model_path}: "
                                f"{model.states} states and {model.actions} actions, shape {expected}")


def policy_bytes(log_probabilities, env: str = "finite-mdp", spec: Optional[str] = None) -> bytes:
    """The weights-only file of a state-table policy."""
    table = np.ascontiguousarray(log_probabilities, dtype="<f4")
    states, actions = table.shape
    header = {"ltlens_env": env, "obs_dim": 1, "action_kind": "discrete", "action_dim": int(actions),
              "squash": False}
    if spec:
        header["spec"] = spec
    header["tensors"] = {"log_probabilities": {"dtype": "float32", "shape": [int(states), int(actions)],
                                               "offset": 0}}
    header["model"] = {"type": "state-table", "states": int(states), "log_probabilities": "log_probabilities"}
    text = json.dumps(header).encode("utf-8")
    return MAGIC + b"%d\n" % len(text) + text + table.tobytes()


def write_policy(path: str, log_probabilities, env: str = "finite-mdp", spec: Optional[str] = None):
    """Writes the policy (a temporary file renamed into place: no file on a failure)."""
    table = _table(log_probabilities, "log_probabilities")
    if (table > 1e-6).any():
        raise InputError("log_probabilities", "a log-probability is positive; give from_q or from_probabilities output")
    write_atomically(path, policy_bytes(table, env, spec))


def read_policy(path: str):
    """(header, log-probabilities [states, actions] float32) of a state-table policy file."""
    with open(path, "rb") as f:
        data = f.read()
    if not data.startswith(MAGIC):
        raise InputError("magic", "not a weights-only policy file", source=path)
    try:
        size_end = data.index(b"\n", len(MAGIC))
        size = int(data[len(MAGIC):size_end])
        if size > MAX_HEADER_BYTES:
            raise InputError("header", f"{size} bytes is more than {MAX_HEADER_BYTES}", source=path)
        header = json.loads(data[size_end + 1:size_end + 1 + size].decode("utf-8"))
        tensor = header["tensors"][header["model"]["log_probabilities"]]
        states, actions = tensor["shape"]
        start = size_end + 1 + size + tensor["offset"]
        values = np.frombuffer(data, dtype="<f4", count=states * actions, offset=start)
    except (ValueError, KeyError, TypeError) as e:
        raise InputError("header", f"not a state-table policy ({type(e).__name__}: {e})", source=path) from None
    return header, values.reshape(states, actions).copy()


def _load_npy(path: str, field: str) -> np.ndarray:
    try:
        # allow_pickle=False: a .npy of Python objects would run code while it loads.
        return np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise InputError("file", "no such file", source=path) from None
    except (OSError, ValueError) as e:
        raise InputError(field, f"cannot read it as a NumPy array ({' '.join(str(e).split())})",
                         source=path) from None


def _parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--q", metavar="Q.npy", help="a Q-table [states, actions] saved with numpy.save")
    src.add_argument("--probabilities", metavar="P.npy", help="action probabilities [states, actions]")
    ap.add_argument("--temperature", type=float, help="with --q: pi = softmax(Q / temperature)")
    ap.add_argument("--model", metavar="F.ltmdp", help="the finite MDP, to check the table's shape against")
    ap.add_argument("--spec", default="", help="the formula the policy was trained for (optional)")
    ap.add_argument("--env", default="finite-mdp", help="the policy's ltlens_env (default finite-mdp)")
    ap.add_argument("--out", required=True, metavar="F.ltp", help="the policy file to write")
    return ap.parse_args(argv)


def _convert(a) -> np.ndarray:
    if a.q:
        if a.temperature is None:
            raise InputError("--temperature", "--q needs a temperature", source=a.q)
        q = _load_npy(a.q, "Q")
        if a.model:
            check_shape(np.shape(q), a.model, "Q")
        return from_q(q, a.temperature)
    if a.temperature is not None:
        raise InputError("--temperature", "only with --q", source=a.probabilities)
    p = _load_npy(a.probabilities, "P")
    if a.model:
        check_shape(np.shape(p), a.model, "P")
    return from_probabilities(p)


def main(argv=None) -> int:
    a = _parse_args(argv)
    source = a.q or a.probabilities
    try:
        table = _convert(a)
        write_policy(a.out, table, a.env, a.spec or None)
    except InputError as e:
        if e.source is None:
            e.source = source
            e.field = "--temperature" if e.field == "temperature" else e.field
        print(str(e), file=sys.stderr)
        return 2
    except OSError as e:
        print(f"{a.out}: cannot write it ({e.strerror})", file=sys.stderr)
        return 2
    print(f"wrote {a.out}: state-table policy for '{a.env}', {table.shape[0]} states, {table.shape[1]} actions")
    return 0


if __name__ == "__main__":
    sys.exit(main())

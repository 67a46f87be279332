"""tools/export_finite_mdp.py: the file it writes (docs/finite-mdp-format.md), read back; the
toy-text tables exported; the command line with --table and with a stand-in for Gymnasium;
every bad input refused with one line, exit status 2 and no file."""

import contextlib
import importlib.util
import io
import json
import os
import tempfile
import textwrap
import unittest

import numpy as np

import support
import export_finite_mdp as ex
import features
import make_models
import toy_text

SIDE, THIRD = (1.0 - 1.0 / 3.0) / 2.0, 1.0 / 3.0

# A chain 0 -> 1 -> 2 with 2 terminal; MUTATE is replaced by one line per bad-input case.
TABLE = """
def table():
    P = {0: {0: [(1.0, 1, 0, False)], 1: [(0.5, 0, 0, False), (0.5, 2, 1, True)]},
         1: {0: [(1.0, 2, 1, True)], 1: [(1.0, 0, 0, False)]},
         2: {0: [(1.0, 2, 0, True)], 1: [(1.0, 2, 0, True)]}}
    t = {"P": P, "n_states": 3, "n_actions": 2, "initial": [1.0, 0.0, 0.0], "horizon": 10}
    MUTATE
    return t
"""
FEATURES = 'FEATURES = [("x", lambda s: float(s), "cells", "the state")]\n'

# A stand-in for Gymnasium: make() and the attributes of FrozenLake's and CliffWalking's
# unwrapped environments that the exporter reads, built from toy_text's tables.
FAKE_GYMNASIUM = """
import numpy as np
import toy_text

class _Space:
    def __init__(self, n):
        self.n = n

class FrozenLakeEnv:
    def __init__(self, map_name="4x4", is_slippery=True):
        t = toy_text.frozen_lake(map_name, is_slippery)
        self.P, self.desc = t["P"], np.asarray(t["grid"]["rows"], dtype="c")
        self.initial_state_distrib = np.array(t["isd"])
        self.observation_space, self.action_space = _Space(t["n_states"]), _Space(4)

class CliffWalkingEnv:
    def __init__(self, is_slippery=False):
        t = toy_text.cliff_walking(is_slippery)
        self.P, self.shape, self.start_state_index = t["P"], (4, 12), np.int64(36)
        self._cliff = np.zeros(self.shape, dtype=bool)
        self._cliff[3, 1:-1] = True
        self.initial_state_distrib = np.array(t["isd"])
        self.observation_space, self.action_space = _Space(48), _Space(4)

class _Spec:
    def __init__(self, steps):
        self.max_episode_steps = steps

class _TimeLimit:
    def __init__(self, env, steps):
        self.unwrapped, self.spec = env, _Spec(steps)

_IDS = {"FrozenLake-v1": (FrozenLakeEnv, {"map_name": "4x4"}, 100),
        "FrozenLake8x8-v1": (FrozenLakeEnv, {"map_name": "8x8"}, 200),
        "CliffWalking-v1": (CliffWalkingEnv, {}, None)}

def make(env_id, **kwargs):
    if env_id not in _IDS:
        raise ValueError(f"Environment {env_id} doesn't exist.")
    cls, defaults, steps = _IDS[env_id]
    return _TimeLimit(cls(**{**defaults, **kwargs}), steps)
"""


def lake_model(name="4x4", **kwargs):
    lake = toy_text.frozen_lake(name, **kwargs)
    return ex.build_from_dict(lake, features.frozen_lake_features(lake["grid"]["rows"]))


def assert_models_equal(test, a, b, header_keys=None):
    for name in ex.ARRAY_DTYPES:
        x, y = getattr(a, name), getattr(b, name)
        if x is None or y is None:
            test.assertIs(x, y, name)
        else:
            test.assertEqual(x.dtype.newbyteorder("<"), y.dtype.newbyteorder("<"), name)
            test.assertTrue(np.array_equal(x, y), name)
    keys = header_keys or set(a.header) | set(b.header)
    test.assertEqual({k: a.header.get(k) for k in keys}, {k: b.header.get(k) for k in keys})


class FileLayout(unittest.TestCase):
    def test_magic_header_and_aligned_little_endian_arrays(self):
        model = lake_model()
        blob = ex.encode(model)
        self.assertTrue(blob.startswith(b"ltlens-finite-mdp 1\n"))
        size_line, rest = blob[len(ex.MAGIC):].split(b"\n", 1)
        header = json.loads(rest[:int(size_line)].decode("utf-8"))
        body = rest[int(size_line):]
        self.assertEqual([header[k] for k in ("states", "actions", "initial", "horizon")], [16, 4, 1, 100])
        for name, layout in header["arrays"].items():
            self.assertEqual(layout["offset"] % 8, 0, name)
            self.assertEqual(layout["dtype"], ex.ARRAY_DTYPES[name])
        rs = header["arrays"]["row_start"]
        row_start = np.frombuffer(body, dtype="<i8", count=rs["count"], offset=rs["offset"])
        self.assertEqual(rs["count"], 16 * 4 + 1)
        self.assertEqual(int(row_start[-1]), header["transitions"])
        pr = header["arrays"]["probability"]
        first = np.frombuffer(body, dtype="<f8", count=2, offset=pr["offset"])
        self.assertEqual(list(first), [SIDE + THIRD, SIDE])  # state 0, left: merged stay, then down
        self.assertEqual(header["arrays"]["position"]["count"], 32)

    def test_round_trip(self):
        for model in (lake_model("4x4"), lake_model("8x8"), lake_model("4x4", is_slippery=False)):
            with tempfile.TemporaryDirectory() as d:
                path = os.path.join(d, "m.ltmdp")
                ex.write_atomically(path, ex.encode(model))
                back = ex.read_model(path)
                assert_models_equal(self, model, back)
                self.assertEqual(os.listdir(d), ["m.ltmdp"])

    def test_write_model_api(self):
        P = {0: {0: [(0.5, 1, 0, True), (0.25, 1, 0, True), (0.25, 0, 0, False), (0.0, 0, 0, True)]},
             1: {0: [(1.0, 1, 0, True)]}}
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "m.ltmdp")
            written = ex.write_model(path, P, 2, 1, {0: 1.0}, 5, [("one", lambda s: 1.0, "", "")],
                                     action_names=["go"], state_names=["a", "b"], title="t")
            back = ex.read_model(path)
        assert_models_equal(self, written, back)
        # Duplicates merged in first-seen order, the zero dropped (it marks nothing terminal).
        self.assertEqual(back.row(0, 0), [(1, 0.75), (0, 0.25)])
        self.assertEqual(back.row(1, 0), [])
        self.assertEqual(list(back.terminal), [0, 1])
        self.assertEqual(back.header["features"], [{"name": "one"}])
        self.assertEqual(back.header["state_names"], ["a", "b"])


class ToyTextModels(unittest.TestCase):
    def test_frozen_lake_terminal_states_have_empty_rows(self):
        model = lake_model("4x4")
        self.assertEqual(set(np.flatnonzero(model.terminal)), {5, 7, 11, 12, 15})
        for s in range(16):
            for a in range(4):
                self.assertEqual(model.row(s, a) == [], bool(model.terminal[s]), (s, a))
        self.assertEqual(model.row(6, 1), [(5, SIDE), (10, THIRD), (7, SIDE)])
        self.assertEqual(model.row(14, 2), [(14, SIDE), (15, THIRD), (10, SIDE)])
        self.assertEqual(model.header["transitions"], sum(len(model.row(s, a)) for s in range(16) for a in range(4)))
        self.assertEqual(list(model.initial_state), [0])

    def test_frozen_lake_features(self):
        model = lake_model("4x4")
        f = dict(zip(model.feature_names, model.features.T))
        self.assertEqual(model.feature_names, ["at_goal", "in_hole", "d_goal", "d_hazard", "row", "col"])
        self.assertEqual(list(np.flatnonzero(f["at_goal"])), [15])
        self.assertEqual(list(np.flatnonzero(f["in_hole"])), [5, 7, 11, 12])
        self.assertEqual((f["d_goal"][0], f["d_hazard"][0], f["d_hazard"][5]), (6.0, 2.0, 0.0))
        self.assertEqual((f["row"][6], f["col"][6]), (1.0, 2.0))
        self.assertEqual(model.position[6].tolist(), [2.0, 1.0])

    def test_cliff_walking(self):
        cliff = toy_text.cliff_walking()
        model = ex.build_from_dict(cliff, features.cliff_walking_features())
        self.assertEqual(list(np.flatnonzero(model.terminal)), [47])
        self.assertEqual(model.row(36, 1), [(36, 1.0)])    # a fall: back to the start
        self.assertEqual(model.row(25, 2), [(36, 1.0)])
        self.assertEqual(model.row(35, 2), [(47, 1.0)])
        self.assertEqual(model.header["action_names"], ["up", "right", "down", "left"])
        f = dict(zip(model.feature_names, model.features.T))
        self.assertEqual(list(np.flatnonzero(f["on_cliff"])), list(range(37, 47)))
        self.assertEqual((f["d_hazard"][36], f["d_hazard"][24], f["d_hazard"][0]), (1.0, 2.0, 4.0))
        slippery = ex.build_from_dict(toy_text.cliff_walking(is_slippery=True), features.cliff_walking_features())
        self.assertEqual(slippery.row(36, 0), [(36, 2 * THIRD), (24, THIRD)])

    def test_committed_examples_are_what_make_models_writes(self):
        with tempfile.TemporaryDirectory() as d:
            with contextlib.redirect_stdout(io.StringIO()):
                make_models.main(["make_models.py", d])
            for name in ("frozenlake8x8.ltmdp", "cliffwalking.ltmdp"):
                with open(os.path.join(d, name), "rb") as f, open(os.path.join(support.EXAMPLES, name), "rb") as g:
                    self.assertEqual(f.read(), g.read(), f"{name}: run examples/finite-mdp/make_models.py")


class BadFiles(unittest.TestCase):
    """read_model refuses what ltlens refuses, naming the field or array."""

    def setUp(self):
        self.model = lake_model()
        self.blob = ex.encode(self.model)

    def with_header(self, change):
        header, body = ex._parse_prefix(self.blob)
        change(header)
        text = json.dumps(header).encode()
        return ex.MAGIC + b"%d\n" % len(text) + text + body

    def assert_refused(self, blob, field):
        with self.assertRaises(ex.InputError) as caught:
            ex.decode(blob)
        self.assertTrue(caught.exception.field.startswith(field), str(caught.exception))

    def test_prefix(self):
        self.assert_refused(b"something else", "magic")
        self.assert_refused(b"ltlens-finite-mdp 2\n10\n{}", "version")
        self.assert_refused(self.blob[:60], "header size")
        self.assert_refused(ex.MAGIC + b"2\n[]", "header")

    def test_header_fields(self):
        self.assert_refused(self.with_header(lambda h: h.pop("horizon")), "horizon")
        self.assert_refused(self.with_header(lambda h: h.update(states=0)), "states")
        self.assert_refused(self.with_header(lambda h: h["features"].append({"name": "row"})), "features[6]")
        self.assert_refused(self.with_header(lambda h: h.update(action_names=["a"])), "action_names")
        self.assert_refused(self.with_header(lambda h: h["arrays"]["next"].update(count=3)), "arrays.next.count")
        self.assert_refused(self.with_header(lambda h: h["arrays"]["next"].update(offset=4)), "arrays.next.offset")
        self.assert_refused(self.with_header(lambda h: h["arrays"]["next"].update(dtype="int64")), "arrays.next.dtype")
        self.assert_refused(self.with_header(lambda h: h["arrays"].pop("terminal")), "arrays.terminal")

    def reencoded(self, **arrays):
        m = self.model
        fields = {name: getattr(m, name).copy() for name in ex.ARRAY_DTYPES}
        fields.update(arrays)
        return ex.encode(ex.FiniteMdp(dict(m.header), **fields))

    def test_array_values(self):
        p = self.model.probability.copy()
        p[0] += 0.01
        self.assert_refused(self.reencoded(probability=p), "probability (state 0, action 0)")
        p[0] = np.nan
        self.assert_refused(self.reencoded(probability=p), "probability[0]")
        n = self.model.next.copy()
        n[3] = 16
        self.assert_refused(self.reencoded(next=n), "next[3]")
        t = self.model.terminal.copy()
        t[0] = 1
        self.assert_refused(self.reencoded(terminal=t), "terminal[0]")
        f = self.model.features.copy()
        f[2, 1] = np.nan
        self.assert_refused(self.reencoded(features=f), "features[13]")
        ip = self.model.initial_probability.copy()
        ip[0] = 0.5
        self.assert_refused(self.reencoded(initial_probability=ip), "initial_probability")


class CommandLine(support.FolderTestCase):

    def write(self, name, text):
        with open(os.path.join(self.dir, name), "w") as f:
            f.write(textwrap.dedent(text))
        return name

    def fake_gymnasium(self):
        folder = os.path.join(self.dir, "site")
        os.makedirs(os.path.join(folder, "gymnasium"))
        with open(os.path.join(folder, "gymnasium", "__init__.py"), "w") as f:
            f.write(FAKE_GYMNASIUM)
        return os.pathsep.join([folder, support.EXAMPLES])

    def test_table_file(self):
        self.write("table.py", f"import sys\nsys.path.insert(0, {support.EXAMPLES!r})\nimport toy_text\n"
                               "def table():\n    return toy_text.frozen_lake('8x8')\n")
        features_file = os.path.join(support.EXAMPLES, "features.py")
        r = support.run_tool("export_finite_mdp.py", "--table", "table.py", "--features", features_file,
                             "--out", "m.ltmdp", cwd=self.dir)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("64 states (11 terminal)", r.stdout)
        back = ex.read_model(os.path.join(self.dir, "m.ltmdp"))
        assert_models_equal(self, back, ex.read_model(os.path.join(support.EXAMPLES, "frozenlake8x8.ltmdp")))

    def test_table_file_with_its_own_features_and_a_horizon(self):
        self.write("t.py", TABLE.replace("MUTATE", "t['features'] = [('x', lambda s, env: env['horizon'] + s)]"))
        r = support.run_tool("export_finite_mdp.py", "--table", "t.py", "--horizon", "7", "--out", "m.ltmdp",
                             cwd=self.dir)
        self.assertEqual(r.returncode, 0, r.stderr)
        back = ex.read_model(os.path.join(self.dir, "m.ltmdp"))
        self.assertEqual(back.header["horizon"], 7)
        self.assertEqual(back.features[:, 0].tolist(), [10.0, 11.0, 12.0])  # fn(state, env) sees table()
        self.assertEqual(back.row(0, 1), [(0, 0.5), (2, 0.5)])
        self.assertEqual(back.terminal.tolist(), [0, 0, 1])

    def test_gym(self):
        path = self.fake_gymnasium()
        features_file = os.path.join(support.EXAMPLES, "features.py")
        r = support.run_tool("export_finite_mdp.py", "--gym", "FrozenLake8x8-v1", "--features", features_file,
                             "--out", "lake.ltmdp", cwd=self.dir, pythonpath=path)
        self.assertEqual(r.returncode, 0, r.stderr)
        lake = ex.read_model(os.path.join(self.dir, "lake.ltmdp"))
        committed = ex.read_model(os.path.join(support.EXAMPLES, "frozenlake8x8.ltmdp"))
        assert_models_equal(self, lake, committed, {"states", "actions", "horizon", "features", "grid", "action_names"})
        self.assertEqual(lake.header["title"], "FrozenLake8x8-v1")
        r = support.run_tool("export_finite_mdp.py", "--gym", "CliffWalking-v1", "--features", features_file,
                             "--horizon", "200", "--out", "cliff.ltmdp", cwd=self.dir, pythonpath=path)
        self.assertEqual(r.returncode, 0, r.stderr)
        cliff = ex.read_model(os.path.join(self.dir, "cliff.ltmdp"))
        committed = ex.read_model(os.path.join(support.EXAMPLES, "cliffwalking.ltmdp"))
        assert_models_equal(self, cliff, committed, {"states", "horizon", "features", "grid", "action_names"})
        r = support.run_tool("export_finite_mdp.py", "--gym", "FrozenLake-v1", "--gym-kwargs", '{"is_slippery": false}',
                             "--features", features_file, "--out", "d.ltmdp", cwd=self.dir, pythonpath=path)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(ex.read_model(os.path.join(self.dir, "d.ltmdp")).row(14, 2), [(15, 1.0)])

    def assert_cli_refuses(self, args, prefix, pythonpath=None):
        before = os.listdir(self.dir)
        r = support.run_tool("export_finite_mdp.py", *args, "--out", "m.ltmdp", cwd=self.dir, pythonpath=pythonpath)
        support.assert_refused(self, r, prefix, self.dir, before)

    def test_bad_tables(self):
        cases = [
            ("P[0][1] = [(0.5, 0, 0, False)]", "t.py: P[0][1]: probabilities sum to 0.5, not 1"),
            ("P[0][0] = [(-0.5, 1, 0, False), (1.5, 0, 0, False)]", "t.py: P[0][0][0]: probability -0.5 is negative"),
            ("P[0][0] = [(float('nan'), 1, 0, False)]", "t.py: P[0][0][0]: probability nan is not a finite number"),
            ("P[0][0] = [(1.0, 3, 0, False)]", "t.py: P[0][0][0]: next state 3 is outside 0..2"),
            ("P[0][0] = [(1.0, -2, 0, False)]", "t.py: P[0][0][0]: next state -2 is outside 0..2"),
            ("P[0][0] = [(1.0, 1.0, 0, False)]", "t.py: P[0][0][0]: next state must be an integer"),
            ("P[0][0] = [(1.0, 1)]", "t.py: P[0][0][0]: expected (prob, next_state, reward, terminated)"),
            ("del P[1][1]", "t.py: P[1][1]: missing"),
            ("P[3] = P[2]", "t.py: P: state 3 is outside 0..2"),
            ("t['n_actions'] = 3", "t.py: P[0][2]: missing"),
            ("t['P'] = 5", "t.py: P: expected a dict or a list"),
            ("P[1][1] = [(1.0, 2, 0, False)]", "t.py: P[1][1][0]: enters state 2 with terminated=False"),
            ("t['initial'] = [0.5, 0.0, 0.0]", "t.py: initial: probabilities sum to 0.5"),
            ("t['initial'] = [1.5, -0.5, 0.0]", "t.py: initial[1]: probability -0.5 is negative"),
            ("t['initial'] = [1.0, 0.0]", "t.py: initial: expected 3 probabilities"),
            ("t['initial'] = {5: 1.0}", "t.py: initial: 5 must be at least 0 and at most 2"),
            ("t['horizon'] = 0", "t.py: horizon: 0 must be at least 1"),
            ("del t['horizon']", "t.py: horizon: missing required key"),
            ("t['n_states'] = 'three'", "t.py: n_states: expected an integer, got str"),
            ("t['action_names'] = ['a']", "t.py: action_names: expected 2 strings"),
            ("t['positions'] = [(0, 0)]", "t.py: positions: expected 3 (x, y) pairs"),
            ("t['grid'] = {'rows': []}", "t.py: grid.rows: expected a non-empty list"),
            ("t['title'] = 'two\\nlines'", "t.py: title: must be one line"),
            ("t['colour'] = 1", "t.py: table: unknown key 'colour'"),
            ("t = [t]", "t.py: table: table() must return a dict"),
            ("1 / 0", "t.py: line 7: ZeroDivisionError: division by zero"),
        ]
        self.write("f.py", FEATURES)
        for mutation, prefix in cases:
            with self.subTest(mutation):
                self.write("t.py", TABLE.replace("MUTATE", mutation))
                self.assert_cli_refuses(["--table", "t.py", "--features", "f.py"], prefix)

    def test_bad_features(self):
        cases = [
            ('FEATURES = [("bad", lambda s: float("nan") if s == 1 else 0.0, "", "")]',
             "f.py: features[0] (bad): state 1: value nan is not a finite number"),
            ('FEATURES = [("big", lambda s: float("inf"))]', "f.py: features[0] (big): state 0: value inf is not a finite"),
            ('FEATURES = [("boom", lambda s: 1 / 0)]', "f.py: features[0] (boom): state 0: ZeroDivisionError: division by zero"),
            ('FEATURES = [("s", lambda s: "x")]', "f.py: features[0] (s): state 0: value must be a number, got str"),
            ('FEATURES = [("a-b", lambda s: 0.0)]', "f.py: features[0]: name 'a-b' must be letters, digits and _"),
            ('FEATURES = [("a", lambda s: 0.0), ("a", lambda s: 1.0)]', "f.py: features[1]: name 'a' is used twice"),
            ('FEATURES = [("a", 3.0)]', "f.py: features[0] (a): the second element must be a function"),
            ('FEATURES = "a"', "f.py: features: expected a list, got str"),
            ("X = 1", "f.py: FEATURES: the file defines neither FEATURES nor features(env)"),
            ("FEATURES = [", "f.py: line 1: SyntaxError"),
            ("def features(env):\n    return env['nope']", "f.py: line 2: KeyError: 'nope'"),
        ]
        self.write("t.py", TABLE.replace("MUTATE", "pass"))
        for text, prefix in cases:
            with self.subTest(text):
                self.write("f.py", text + "\n")
                self.assert_cli_refuses(["--table", "t.py", "--features", "f.py"], prefix)

    def test_bad_command_lines(self):
        self.write("t.py", TABLE.replace("MUTATE", "pass"))
        self.write("f.py", FEATURES)
        self.write("empty.py", "x = 1\n")
        self.assert_cli_refuses(["--table", "missing.py", "--features", "f.py"], "missing.py: file: no such file")
        self.assert_cli_refuses(["--table", "empty.py", "--features", "f.py"],
                                "empty.py: table: the file defines no function table()")
        self.assert_cli_refuses(["--table", "t.py"], "t.py: features: none given")
        self.assert_cli_refuses(["--gym", "FrozenLake-v1"], "FrozenLake-v1: --features: --gym needs a features file")
        path = self.fake_gymnasium()
        self.assert_cli_refuses(["--gym", "Nope-v0", "--features", "f.py"], "Nope-v0: gymnasium.make: ValueError", path)
        self.assert_cli_refuses(["--gym", "CliffWalking-v1", "--features", "f.py"],
                                "CliffWalking-v1: horizon: the environment has no time limit; give --horizon N", path)
        self.assert_cli_refuses(["--gym", "FrozenLake-v1", "--gym-kwargs", "{oops", "--features", "f.py"],
                                "FrozenLake-v1: --gym-kwargs: invalid JSON", path)

    def test_gymnasium_is_not_needed(self):
        if importlib.util.find_spec("gymnasium") is not None:
            self.skipTest("gymnasium is installed here")
        self.write("f.py", FEATURES)
        self.assert_cli_refuses(["--gym", "FrozenLake-v1", "--features", "f.py"],
                                "FrozenLake-v1: gymnasium: not installed")

    def test_an_unwritable_output_and_an_old_file_left_alone(self):
        self.write("t.py", TABLE.replace("MUTATE", "pass"))
        self.write("f.py", FEATURES)
        before = os.listdir(self.dir)
        r = support.run_tool("export_finite_mdp.py", "--table", "t.py", "--features", "f.py",
                             "--out", os.path.join("no", "such", "m.ltmdp"), cwd=self.dir)
        support.assert_refused(self, r, os.path.join("no", "such", "m.ltmdp") + ": cannot write it", self.dir, before)
        self.write("m.ltmdp", "old")
        self.write("t.py", TABLE.replace("MUTATE", "t['horizon'] = -1"))
        before = os.listdir(self.dir)
        r = support.run_tool("export_finite_mdp.py", "--table", "t.py", "--features", "f.py", "--out", "m.ltmdp",
                             cwd=self.dir)
        support.assert_refused(self, r, "t.py: horizon", self.dir, before)
        with open(os.path.join(self.dir, "m.ltmdp")) as f:
            self.assertEqual(f.read(), "old")


if __name__ == "__main__":
    unittest.main()

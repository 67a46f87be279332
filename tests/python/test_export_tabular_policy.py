"""tools/export_tabular_policy.py: the state-table policy file (docs/policy-files.md) from a
Q-table or from action probabilities, and every bad input refused with one line, exit status 2
and no file."""

import json
import os
import tempfile
import unittest

import numpy as np

import support
import export_finite_mdp as ex
import export_tabular_policy as tp

LAKE = os.path.join(support.EXAMPLES, "frozenlake8x8.ltmdp")


def parse(path):
    """(header, float32 [S, A]) read with the format's rules, not with the tool's reader."""
    with open(path, "rb") as f:
        data = f.read()
    assert data.startswith(b"ltlens-policy 1\n")
    size_line, rest = data[len(b"ltlens-policy 1\n"):].split(b"\n", 1)
    header = json.loads(rest[:int(size_line)].decode("utf-8"))
    body = rest[int(size_line):]
    shape = header["tensors"]["log_probabilities"]["shape"]
    assert len(body) == 4 * shape[0] * shape[1], len(body)
    return header, np.frombuffer(body, dtype="<f4").reshape(shape)


def reference_log_softmax(q, temperature):
    q = np.asarray(q, dtype=np.float64) / temperature
    out = np.empty_like(q)
    for s, row in enumerate(q):
        m = row.max()
        out[s] = row - m - np.log(np.sum(np.exp(row - m)))
    return np.maximum(out, -80.0)


class Conversions(unittest.TestCase):
    def test_softmax_of_q_over_temperature(self):
        q = np.random.default_rng(7).normal(size=(64, 4)) * 3
        for t in (0.05, 1.0, 10.0):
            self.assertTrue(np.allclose(tp.from_q(q, t), reference_log_softmax(q, t), atol=1e-12, rtol=0))

    def test_stable_for_large_q_and_floored(self):
        q = np.array([[1e4, 0.0, -1e4], [5.0, 5.0, 5.0]])
        logs = tp.from_q(q, 0.01)
        self.assertEqual(logs[0].tolist(), [0.0, -80.0, -80.0])
        self.assertTrue(np.allclose(logs[1], np.log(1 / 3)))

    def test_probabilities_with_zeros(self):
        logs = tp.from_probabilities([[1.0, 0.0], [0.25, 0.75]])
        self.assertEqual(logs[0].tolist(), [0.0, -80.0])
        self.assertTrue(np.allclose(np.exp(logs[1]), [0.25, 0.75]))


class CommandLine(support.FolderTestCase):

    def save(self, name, array, **kwargs):
        np.save(os.path.join(self.dir, name), array, **kwargs)
        return name

    def test_q_table_for_the_lake(self):
        q = np.random.default_rng(3).normal(size=(64, 4))
        self.save("q.npy", q)
        r = support.run_tool("export_tabular_policy.py", "--q", "q.npy", "--temperature", "0.5",
                             "--model", LAKE, "--spec", "F(psi_goal) & G(!psi_hole)", "--out", "p.ltp", cwd=self.dir)
        self.assertEqual(r.returncode, 0, r.stderr)
        header, logs = parse(os.path.join(self.dir, "p.ltp"))
        self.assertEqual(header, {
            "ltlens_env": "finite-mdp", "obs_dim": 1, "action_kind": "discrete", "action_dim": 4,
            "squash": False, "spec": "F(psi_goal) & G(!psi_hole)",
            "tensors": {"log_probabilities": {"dtype": "float32", "shape": [64, 4], "offset": 0}},
            "model": {"type": "state-table", "states": 64, "log_probabilities": "log_probabilities"}})
        self.assertTrue(np.allclose(np.exp(logs.astype(np.float64)).sum(axis=1), 1.0, atol=1e-6, rtol=0))
        self.assertTrue(np.array_equal(logs, reference_log_softmax(q, 0.5).astype("<f4")))
        again, again_logs = tp.read_policy(os.path.join(self.dir, "p.ltp"))
        self.assertEqual(again, header)
        self.assertTrue(np.array_equal(again_logs, logs))

    def test_probabilities_without_a_spec_or_model(self):
        p = np.full((3, 2), 0.5)
        p[1] = [1.0, 0.0]
        self.save("p.npy", p)
        r = support.run_tool("export_tabular_policy.py", "--probabilities", "p.npy", "--env", "my-grid",
                             "--out", "p.ltp", cwd=self.dir)
        self.assertEqual(r.returncode, 0, r.stderr)
        header, logs = parse(os.path.join(self.dir, "p.ltp"))
        self.assertNotIn("spec", header)
        self.assertEqual((header["ltlens_env"], header["model"]["states"], header["action_dim"]), ("my-grid", 3, 2))
        self.assertEqual(logs[1].tolist(), [0.0, -80.0])
        self.assertTrue(np.allclose(np.exp(logs.astype(np.float64)).sum(axis=1), 1.0, atol=1e-6, rtol=0))

    def assert_cli_refuses(self, args, prefix):
        before = os.listdir(self.dir)
        r = support.run_tool("export_tabular_policy.py", *args, "--out", "p.ltp", cwd=self.dir)
        support.assert_refused(self, r, prefix, self.dir, before)

    def test_bad_q_tables(self):
        q = np.zeros((64, 4))
        q[1, 2] = np.nan
        self.save("nan.npy", q)
        self.save("flat.npy", np.zeros(64))
        self.save("small.npy", np.zeros((16, 4)))
        self.save("ok.npy", np.zeros((64, 4)))
        self.save("objects.npy", np.array([{"a": 1}], dtype=object), allow_pickle=True)
        with open(os.path.join(self.dir, "text.npy"), "w") as f:
            f.write("not numpy")
        self.save("large.npy", np.full((64, 4), 1e10))
        cases = [
            ("nan.npy", ["1"], "nan.npy: Q[1][2]: value nan is not a finite number"),
            ("flat.npy", ["1"], "flat.npy: Q: expected a 2-D array [states, actions], got shape (64,)"),
            ("small.npy", ["1", "--model", LAKE],
             f"small.npy: Q: shape (16, 4) does not match the model {LAKE}: 64 states and 4 actions, "
             "shape (64, 4)"),
            ("ok.npy", ["0"], "ok.npy: --temperature: 0.0 must be a positive number"),
            ("ok.npy", ["-1"], "ok.npy: --temperature: -1.0 must be a positive number"),
            ("ok.npy", ["nan"], "ok.npy: --temperature: nan must be a positive number"),
            ("large.npy", ["1e-308"], "large.npy: --temperature: Q / 1e-308 overflows"),
            ("objects.npy", ["1"], "objects.npy: Q: cannot read it as a NumPy array"),
            ("text.npy", ["1"], "text.npy: Q: cannot read it as a NumPy array"),
            ("missing.npy", ["1"], "missing.npy: file: no such file"),
        ]
        for name, temperature, prefix in cases:
            with self.subTest(prefix):
                self.assert_cli_refuses(["--q", name, "--temperature", *temperature], prefix)
        self.assert_cli_refuses(["--q", "ok.npy"], "ok.npy: --temperature: --q needs a temperature")

    def test_bad_probabilities(self):
        self.save("negative.npy", np.array([[1.5, -0.5], [0.5, 0.5]]))
        self.save("nan.npy", np.array([[0.5, 0.5], [np.nan, 0.5]]))
        self.save("sum.npy", np.array([[0.5, 0.5], [0.5, 0.4]]))
        self.save("ok.npy", np.array([[0.5, 0.5], [0.5, 0.5]]))
        cases = [
            (["negative.npy"], "negative.npy: P[0][1]: probability -0.5 is negative"),
            (["nan.npy"], "nan.npy: P[1][0]: value nan is not a finite number"),
            (["sum.npy"], "sum.npy: P[1]: sums to 0.9, not 1 (within 1e-06)"),
            (["ok.npy", "--model", LAKE], "ok.npy: P: shape (2, 2) does not match the model"),
            (["ok.npy", "--temperature", "1"], "ok.npy: --temperature: only with --q"),
        ]
        for args, prefix in cases:
            with self.subTest(prefix):
                self.assert_cli_refuses(["--probabilities", *args], prefix)

    def test_a_bad_model_file(self):
        self.save("ok.npy", np.zeros((64, 4)))
        with open(LAKE, "rb") as f:
            blob = bytearray(f.read())
        with open(os.path.join(self.dir, "cut.ltmdp"), "wb") as f:
            f.write(blob[:len(blob) // 2])
        with open(os.path.join(self.dir, "other.ltmdp"), "wb") as f:
            f.write(b"ltlens-policy 1\n")
        self.assert_cli_refuses(["--q", "ok.npy", "--temperature", "1", "--model", "other.ltmdp"],
                                "other.ltmdp: magic: not a finite-MDP file")
        self.assert_cli_refuses(["--q", "ok.npy", "--temperature", "1", "--model", "cut.ltmdp"],
                                "cut.ltmdp: arrays.")
        self.assert_cli_refuses(["--q", "ok.npy", "--temperature", "1", "--model", "none.ltmdp"],
                                "none.ltmdp: file: cannot read it")

    def test_an_old_file_is_left_alone(self):
        self.save("nan.npy", np.array([[np.nan, 0.0]]))
        with open(os.path.join(self.dir, "p.ltp"), "w") as f:
            f.write("old")
        self.assert_cli_refuses(["--q", "nan.npy", "--temperature", "1"], "nan.npy: Q[0][0]")
        with open(os.path.join(self.dir, "p.ltp")) as f:
            self.assertEqual(f.read(), "old")


class Api(unittest.TestCase):
    def test_write_policy_refuses_positive_log_probabilities(self):
        with tempfile.TemporaryDirectory() as d:
            with self.assertRaises(ex.InputError):
                tp.write_policy(os.path.join(d, "p.ltp"), [[0.5, -1.0]])
            self.assertEqual(os.listdir(d), [])


if __name__ == "__main__":
    unittest.main()

#!/usr/bin/env python3
"""Makes a FrozenLake 4x4 experiment the way a Gymnasium user would, for tst_python_finite:
the model from the toy-text table, a Q-table by value iteration on Gymnasium's own rewards
(what tabular Q-learning converges to), and the policy softmax(Q / 0.01) from it.

    /usr/bin/python3 tests/python/lake_q_target.py OUTPUT_FOLDER
"""

import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
sys.path.insert(0, os.path.join(ROOT, "tools"))
sys.path.insert(0, os.path.join(ROOT, "examples", "finite-mdp"))

import export_finite_mdp  # noqa: E402
import export_tabular_policy  # noqa: E402
import features  # noqa: E402
import toy_text  # noqa: E402


def q_values(table, gamma=0.99, sweeps=2000):
    """Bellman optimality on Gymnasium's table: terminated transitions end with their reward."""
    n, m = table["n_states"], table["n_actions"]
    q = np.zeros((n, m))
    for _ in range(sweeps):
        v = q.max(axis=1)
        new = np.zeros_like(q)
        for s in range(n):
            for a in range(m):
                new[s, a] = sum(p * (r + (0.0 if done else gamma * v[t]))
                                for p, t, r, done in table["P"][s][a])
        if np.abs(new - q).max() < 1e-12:
            return new
        q = new
    return q


def main(out):
    table = toy_text.frozen_lake("4x4")
    export_finite_mdp.write_table(os.path.join(out, "lake4.ltmdp"), table,
                                  features.frozen_lake_features(table["grid"]["rows"]))
    q = q_values(table)
    np.save(os.path.join(out, "q.npy"), q)
    export_tabular_policy.write_policy(os.path.join(out, "lake4_target.ltp"),
                                       export_tabular_policy.from_q(q, 0.01))
    experiment = {
        "name": "lake4-q",
        "environment": {"type": "finite-mdp", "file": "lake4.ltmdp"},
        "predicates": [
            {"name": "psi_goal", "feature": "at_goal", "threshold": 0.5, "comparison": ">"},
            {"name": "psi_hole", "feature": "in_hole", "threshold": 0.5, "comparison": ">"},
            {"name": "psi_edge", "feature": "d_hazard", "threshold": 1.5},
        ],
        "target": {"policy": "lake4_target.ltp"},
        "learner": {"type": "soft-vi", "calibrate_temperature": True},
        "search": {"unused_predicates": True},
    }
    with open(os.path.join(out, "lake4.json"), "w") as f:
        json.dump(experiment, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))

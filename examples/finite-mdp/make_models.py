#!/usr/bin/env python3
"""Writes frozenlake8x8.ltmdp and cliffwalking.ltmdp from toy_text.py and features.py.

    /usr/bin/python3 examples/finite-mdp/make_models.py [OUTPUT_FOLDER]

The folder defaults to this one; the files there are committed and a test checks that this
script still writes them byte for byte.
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools"))

import export_finite_mdp as ex  # noqa: E402
import features  # noqa: E402
import toy_text  # noqa: E402

MODELS = {
    "frozenlake8x8.ltmdp": lambda: (toy_text.frozen_lake("8x8"), features.frozen_lake_features),
    "cliffwalking.ltmdp": lambda: (toy_text.cliff_walking(), features.cliff_walking_features),
}


def main(argv):
    out = argv[1] if len(argv) > 1 else HERE
    for name, make in MODELS.items():
        table, feature_list = make()
        path = os.path.join(out, name)
        model = ex.write_table(path, table, feature_list(table["grid"]["rows"]))
        print(f"wrote {path}: {model.states} states, {model.header['transitions']} transitions")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

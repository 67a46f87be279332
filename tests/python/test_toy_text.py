"""examples/finite-mdp/toy_text.py against the published rules of Gymnasium's FrozenLake-v1,
FrozenLake8x8-v1 and CliffWalking-v1 (gymnasium/envs/toy_text/ and their registrations)."""

import math
import unittest

import support  # noqa: F401  (puts the example folder on the path)
import toy_text

THIRD = 1.0 / 3.0
SIDE = (1.0 - 1.0 / 3.0) / 2.0  # Gymnasium 1.2.1's perpendicular probability
LEFT, DOWN, RIGHT, UP = 0, 1, 2, 3  # FrozenLake
C_UP, C_RIGHT, C_DOWN, C_LEFT = 0, 1, 2, 3  # CliffWalking


def terminated_targets(P):
    return {n for rows in P.values() for entries in rows.values() for p, n, _, done in entries if done}


def cells(rows, letters):
    return {r * len(rows[0]) + c for r, row in enumerate(rows) for c, ch in enumerate(row) if ch in letters}


class FrozenLake(unittest.TestCase):
    def test_maps(self):
        self.assertEqual(toy_text.frozen_lake("4x4")["grid"]["rows"], ["SFFF", "FHFH", "FFFH", "HFFG"])
        self.assertEqual(toy_text.frozen_lake("8x8")["grid"]["rows"],
                         ["SFFFFFFF", "FFFFFFFF", "FFFHFFFF", "FFFFFHFF",
                          "FFFHFFFF", "FHHFFFHF", "FHFFHFHF", "FFFHFFFG"])

    def test_sizes_actions_and_time_limits(self):
        for name, states, horizon in (("4x4", 16, 100), ("8x8", 64, 200)):
            lake = toy_text.frozen_lake(name)
            self.assertEqual((lake["n_states"], lake["n_actions"], lake["horizon"]), (states, 4, horizon))
            self.assertEqual(sorted(lake["P"]), list(range(states)))
            self.assertTrue(all(sorted(lake["P"][s]) == [0, 1, 2, 3] for s in range(states)))
        self.assertEqual(toy_text.frozen_lake()["action_names"], ["left", "down", "right", "up"])

    def test_rows_sum_to_one(self):
        for name in ("4x4", "8x8"):
            for slippery in (True, False):
                P = toy_text.frozen_lake(name, is_slippery=slippery)["P"]
                for s, rows in P.items():
                    for a, entries in rows.items():
                        self.assertAlmostEqual(math.fsum(e[0] for e in entries), 1.0, delta=1e-12,
                                               msg=f"{name} P[{s}][{a}]")

    def test_slippery_moves_in_gymnasiums_order(self):
        P4 = toy_text.frozen_lake("4x4")["P"]
        # The intended move a, with a-1 before it and a+1 after it, a third each.
        self.assertEqual(P4[0][LEFT], [(SIDE, 0, 0, False), (THIRD, 0, 0, False), (SIDE, 4, 0, False)])
        self.assertEqual(P4[6][DOWN], [(SIDE, 5, 0, True), (THIRD, 10, 0, False), (SIDE, 7, 0, True)])
        self.assertEqual(P4[14][RIGHT], [(SIDE, 14, 0, False), (THIRD, 15, 1, True), (SIDE, 10, 0, False)])
        P8 = toy_text.frozen_lake("8x8")["P"]
        self.assertEqual(P8[0][RIGHT], [(SIDE, 8, 0, False), (THIRD, 1, 0, False), (SIDE, 0, 0, False)])
        self.assertEqual(P8[55][DOWN], [(SIDE, 54, 0, True), (THIRD, 63, 1, True), (SIDE, 55, 0, False)])
        self.assertEqual(SIDE, 0.33333333333333337)  # one ulp above 1/3, as Gymnasium computes it
        self.assertEqual(toy_text.frozen_lake("4x4", success_rate=THIRD)["P"][6][DOWN][0][0], SIDE)

    def test_not_slippery(self):
        P = toy_text.frozen_lake("4x4", is_slippery=False)["P"]
        self.assertEqual(P[14][RIGHT], [(1.0, 15, 1, True)])
        self.assertEqual(P[0][LEFT], [(1.0, 0, 0, False)])
        self.assertEqual(P[0][DOWN], [(1.0, 4, 0, False)])
        self.assertEqual(P[4][DOWN], [(1.0, 8, 0, False)])
        self.assertEqual(P[1][DOWN], [(1.0, 5, 0, True)])

    def test_end_states_are_the_holes_and_the_goal(self):
        for name, expected in (("4x4", {5, 7, 11, 12, 15}), ("8x8", None)):
            lake = toy_text.frozen_lake(name)
            holes_and_goal = cells(lake["grid"]["rows"], "HG")
            if expected is not None:
                self.assertEqual(holes_and_goal, expected)
            self.assertEqual(terminated_targets(lake["P"]), holes_and_goal)
            for s in holes_and_goal:
                for a in range(4):
                    self.assertEqual(lake["P"][s][a], [(1.0, s, 0, True)])  # Gymnasium's self-loop

    def test_initial_distribution(self):
        for name, states in (("4x4", 16), ("8x8", 64)):
            isd = toy_text.frozen_lake(name)["isd"]
            self.assertEqual(isd, [1.0] + [0.0] * (states - 1))

    def test_positions_are_column_and_row(self):
        self.assertEqual(toy_text.frozen_lake("8x8")["positions"][13], (5, 1))


class CliffWalking(unittest.TestCase):
    def setUp(self):
        self.cliff = toy_text.cliff_walking()
        self.P = self.cliff["P"]

    def test_states_actions_start_and_goal(self):
        self.assertEqual((self.cliff["n_states"], self.cliff["n_actions"]), (48, 4))
        self.assertEqual(sorted(self.P), list(range(48)))
        self.assertEqual(self.cliff["action_names"], ["up", "right", "down", "left"])
        self.assertEqual(self.cliff["isd"], [1.0 if s == 36 else 0.0 for s in range(48)])
        self.assertEqual(self.cliff["grid"]["rows"][3], "SCCCCCCCCCCG")
        self.assertEqual(terminated_targets(self.P), {47})

    def test_moves_from_the_start(self):
        self.assertEqual(self.P[36][C_UP], [(1.0, 24, -1, False)])
        self.assertEqual(self.P[36][C_RIGHT], [(1.0, 36, -100, False)])  # onto the cliff: back to start
        self.assertEqual(self.P[36][C_DOWN], [(1.0, 36, -1, False)])     # the border
        self.assertEqual(self.P[36][C_LEFT], [(1.0, 36, -1, False)])

    def test_the_cliff_sends_back_to_the_start_without_ending(self):
        for col in range(1, 11):
            self.assertEqual(self.P[24 + col][C_DOWN], [(1.0, 36, -100, False)], col)
        self.assertEqual(self.P[35][C_DOWN], [(1.0, 47, -1, True)])
        self.assertEqual(self.P[24][C_RIGHT], [(1.0, 25, -1, False)])

    def test_every_step_costs_one_except_a_fall(self):
        rewards = {e[2] for rows in self.P.values() for entries in rows.values() for e in entries}
        self.assertEqual(rewards, {-1, -100})
        for rows in self.P.values():
            for entries in rows.values():
                for _, n, r, done in entries:
                    if r == -100:
                        self.assertEqual((n, done), (36, False))

    def test_no_time_limit_in_gymnasium_so_a_documented_horizon(self):
        self.assertEqual(self.cliff["horizon"], 200)

    def test_slippery(self):
        P = toy_text.cliff_walking(is_slippery=True)["P"]
        self.assertEqual(P[36][C_UP], [(THIRD, 36, -1, False), (THIRD, 24, -1, False),
                                       (THIRD, 36, -100, False)])
        for rows in P.values():
            for entries in rows.values():
                self.assertAlmostEqual(math.fsum(e[0] for e in entries), 1.0, delta=1e-12)

    def test_the_variant_where_a_fall_ends_the_episode(self):
        P = toy_text.cliff_walking(cliff_ends_episode=True)["P"]
        self.assertEqual(P[36][C_RIGHT], [(1.0, 37, -100, True)])
        self.assertEqual(terminated_targets(P), set(range(37, 48)))


if __name__ == "__main__":
    unittest.main()

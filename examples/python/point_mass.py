"""A point mass in a 2 m arena reaches a goal disc among obstacle discs (Python port)."""
# The same environment as the C++ plugin examples/environments/point_mass, written as a
# Gymnasium-style class: ltlens runs it through its `python` environment type
# (docs/environments/python.md). Gymnasium itself is optional; without it, a two-line stand-in
# for its Box space is enough, because ltlens reads spaces by duck typing.

import math
import random

try:
    from gymnasium.spaces import Box
except ImportError:  # ltlens needs only .shape, .low and .high

    class Box:
        def __init__(self, low, high, shape):
            self.low, self.high, self.shape = [low] * shape[0], [high] * shape[0], shape


HALF = 1.0  # the arena spans [-1, 1]^2


def _disc(d):
    return (float(d["x"]), float(d["y"]), float(d["radius"]))


class PointMassEnv:
    """point mass (2 m arena, goal disc, obstacles), in Python"""

    # The name its policies carry: the C++ plugin's, so that one target serves both.
    ltlens_name = "point-mass"
    feature_units = {"d_goal": "m", "d_obstacle": "m", "speed": "m/s", "d_wall": "m"}
    feature_descriptions = {
        "d_goal": "the mass to the goal's centre",
        "d_obstacle": "the mass to the nearest obstacle's edge (< 0 inside one)",
        "speed": "the mass's speed",
        "d_wall": "the mass to the nearest wall",
    }
    action_names = ["push x", "push y"]

    def __init__(self, goal=None, obstacles=None, start=None, max_steps=100, dt=0.1,
                 acceleration=2.0, damping=0.9):
        self.goal = _disc(goal or {"x": 0.7, "y": 0.7, "radius": 0.2})
        if obstacles is None:
            obstacles = [{"x": 0.0, "y": 0.1, "radius": 0.25},
                         {"x": 0.45, "y": -0.45, "radius": 0.2}]
        self.obstacles = [_disc(o) for o in obstacles]
        self.start = _disc(start or {"x": -0.7, "y": -0.7, "radius": 0.15})
        self.max_episode_steps = int(max_steps)
        self.dt, self.acceleration, self.damping = float(dt), float(acceleration), float(damping)
        self.action_space = Box(-1.0, 1.0, (2,))
        self.state = (0.0, 0.0, 0.0, 0.0)
        self.rng = random.Random(0)

    # Gymnasium's API ------------------------------------------------------------------------
    def reset(self, seed=None, options=None):
        if seed is not None:
            self.rng = random.Random(seed)
        sx, sy, r = self.start
        x = min(max(sx + r * self.rng.uniform(-1.0, 1.0), -HALF), HALF)
        y = min(max(sy + r * self.rng.uniform(-1.0, 1.0), -HALF), HALF)
        self.state = (x, y, 0.0, 0.0)
        return self._observation(), {}

    def step(self, action):
        x, y, vx, vy = self.state
        before = self._goal_distance(x, y)
        ax = min(max(float(action[0]), -1.0), 1.0)
        ay = min(max(float(action[1]), -1.0), 1.0)
        vx = self.damping * vx + self.acceleration * ax * self.dt
        vy = self.damping * vy + self.acceleration * ay * self.dt
        x += vx * self.dt
        y += vy * self.dt
        if abs(x) > HALF:  # the walls stop the mass
            x, vx = math.copysign(HALF, x), 0.0
        if abs(y) > HALF:
            y, vy = math.copysign(HALF, y), 0.0
        self.state = (x, y, vx, vy)
        failure = self._obstacle_gap(x, y) < 0.0
        success = self._goal_distance(x, y) < self.goal[2]
        reward = (before - self._goal_distance(x, y)) + (1.0 if success else 0.0) \
            - (1.0 if failure else 0.0)
        info = {"is_success": success, "failure": failure}
        return self._observation(), reward, failure or success, False, info

    # What ltlens adds ---------------------------------------------------------------------
    def features(self, obs):
        x, y, vx, vy = self.state
        return {
            "d_goal": self._goal_distance(x, y),
            "d_obstacle": self._obstacle_gap(x, y),
            "speed": math.hypot(vx, vy),
            "d_wall": HALF - max(abs(x), abs(y)),
        }

    def render_scene(self, obs):
        x, y, vx, vy = self.state
        gx, gy, gr = self.goal
        shapes = [
            {"kind": "rect", "role": "territory-none", "x": 0, "y": 0, "w": 2 * HALF,
             "h": 2 * HALF},
            {"kind": "circle", "role": "goal", "x": gx + HALF, "y": HALF - gy, "w": gr,
             "label": "goal"},
        ]
        shapes += [{"kind": "circle", "role": "hazard", "x": ox + HALF, "y": HALF - oy, "w": r}
                   for ox, oy, r in self.obstacles]
        heading = math.atan2(-vy, vx)
        shapes.append({"kind": "circle", "role": "agent-blue", "x": x + HALF, "y": HALF - y,
                       "w": 0.05, "heading": heading})
        shapes.append({"kind": "line", "role": "agent-blue", "x": x + HALF, "y": HALF - y,
                       "w": vx * 0.3, "h": -vy * 0.3, "heading": heading})
        return {"width": 2 * HALF, "height": 2 * HALF, "shapes": shapes}

    def caption(self, obs):
        x, y, vx, vy = self.state
        return "mass (%.2f, %.2f) %.2f m/s, goal %.2f m" % (
            x, y, math.hypot(vx, vy), self._goal_distance(x, y))

    # ----------------------------------------------------------------------------------------
    def _observation(self):
        x, y, vx, vy = self.state
        obs = [x, y, vx, vy, self.goal[0] - x, self.goal[1] - y]
        for ox, oy, _ in self.obstacles:
            obs += [ox - x, oy - y]
        return obs

    def _goal_distance(self, x, y):
        return math.hypot(x - self.goal[0], y - self.goal[1])

    def _obstacle_gap(self, x, y):
        if not self.obstacles:
            return 10.0
        return min(math.hypot(x - ox, y - oy) - r for ox, oy, r in self.obstacles)

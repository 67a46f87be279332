"""A walk on a line, and ways for a Python environment to go wrong."""
# Test environments for the `python` type (tests/integration/tst_python_env.cpp,
# tests/app/tst_main_window.cpp). Walk is a good one; each other class breaks one rule of the API,
# at describe time, after `fail_after` steps of its process, or once the file `fail_when` exists.

import math
import os
import random

# Steps taken by every instance in this process (one host): a failure after N steps then comes
# mid-search, past the target's training, however the steps are spread over instances.
steps_in_process = 0


class Discrete:
    def __init__(self, n):
        self.n = n


class Box:
    def __init__(self, low, high, shape):
        self.low, self.high, self.shape = low, high, shape


class Walk:
    """a walker on [-2, 2] steps left or right"""

    feature_units = {"x": "m"}
    action_names = ["left", "stay", "right"]

    def __init__(self, fail_after=-1, max_steps=None, fail_when=None):
        self.action_space = Discrete(3)
        if max_steps is not None:
            self.max_episode_steps = max_steps
        self.fail_after = fail_after
        self.fail_when = fail_when  # a file: steps fail once it exists
        self.steps = 0
        self.x = 0.0
        self.rng = random.Random(0)

    def reset(self, seed=None, options=None):
        self.rng = random.Random(seed)
        self.x = self.rng.uniform(-1.0, 1.0)
        self.steps = 0
        return [self.x, 0.0], {}

    def step(self, action):
        global steps_in_process
        steps_in_process += 1
        self.steps += 1
        if 0 <= self.fail_after < steps_in_process or (
                self.fail_when and os.path.exists(self.fail_when)):
            return self.broken()
        self.x = min(max(self.x + 0.25 * (int(action) - 1), -2.0), 2.0)
        done = abs(self.x) >= 2.0
        return [self.x, float(self.steps % 7)], -abs(self.x), done, False, {"failure": done}

    def broken(self):
        raise ValueError("the step broke at %d" % steps_in_process)

    def features(self, obs):
        return {"x": obs[0], "distance": abs(obs[0]), "pid": float(os.getpid())}


def walk_features(obs):
    return {"x": obs[0], "distance": abs(obs[0])}


class WithoutFeatures:
    action_space = Discrete(2)
    max_episode_steps = 10

    def reset(self, seed=None):
        return [0.0], {}

    def step(self, action):
        return [0.0], 0.0, False, False, {}


class NoStep:
    action_space = Discrete(2)

    def reset(self, seed=None):
        return [0.0], {}


class NoTimeLimit(WithoutFeatures):
    max_episode_steps = None

    def features(self, obs):
        return {"x": 0.0}


class ResetOneValue(Walk):
    def reset(self, seed=None, options=None):
        return [0.0, 0.0]


class FourValues(Walk):
    def broken(self):
        return [self.x, 0.0], 0.0, False, {}


class WrongShape(Walk):
    def broken(self):
        return [self.x, 0.0, 1.0], 0.0, False, False, {}


class NanObservation(Walk):
    def broken(self):
        return [math.nan, 0.0], 0.0, False, False, {}


class FeaturesRaise(Walk):
    def broken(self):
        return [self.x, 0.0], 0.0, False, False, {}

    def features(self, obs):
        if 0 <= self.fail_after < steps_in_process:
            raise KeyError("no such landmark")
        return Walk.features(self, obs)


class HostCrash(Walk):
    def broken(self):
        os._exit(3)


class NoFeatures(WithoutFeatures):
    pass


class Continuous(Walk):
    """a walker pushed by a box action in [0, 4]"""

    def __init__(self, **kw):
        Walk.__init__(self, **kw)
        self.action_space = Box([0.0], [4.0], (1,))
        self.last = None

    def step(self, action):
        self.last = float(action[0])
        self.x = min(max(self.x + 0.1 * (self.last - 2.0), -2.0), 2.0)
        return [self.x, self.last], 0.0, False, False, {}

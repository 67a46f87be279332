#!/usr/bin/env python3
"""Wrap a PyTorch actor into an ltlens policy file (TorchScript, docs/policy-files.md).

Plain PyTorch (tested by ltlens' test suite with Debian's python3-torch):

    import torch, export_pytorch_policy as ex
    actor = torch.nn.Sequential(torch.nn.Linear(5, 64), torch.nn.Tanh(), torch.nn.Linear(64, 5))
    ex.save(ex.discrete(actor, env="ctf", obs_dim=5, n_actions=5, spec="F(...) & G(...)"), "p.pt")
    # Gaussian: ex.gaussian(mean_net, log_std, env=..., obs_dim=..., action_dim=..., squash=...)
    # where log_std is a tensor [d] (state-independent) or a module obs -> [B, d].

Stable-Baselines3 (on your side; SB3 is not a Debian package, so ltlens' tests do not run this):

    python3 tools/export_pytorch_policy.py --sb3 ppo_model.zip --algo ppo --env ctf --out p.pt

Only Box observations (MlpPolicy) are supported; for MultiInputPolicy flatten the observation
first. The command line also wraps a whole module saved with torch.save:

    python3 tools/export_pytorch_policy.py --module actor.pth --kind discrete --env ctf \
        --obs-dim 5 --action-dim 5 --out p.pt
"""

import argparse
import sys
from typing import Optional, Tuple

import torch


class DiscretePolicy(torch.nn.Module):
    ltlens_env: str
    obs_dim: int
    action_kind: str
    action_dim: int
    squash: bool
    spec: str

    def __init__(self, logits_net: torch.nn.Module, env: str, obs_dim: int, n_actions: int, spec: str = ""):
        super().__init__()
        self.net = logits_net
        self.ltlens_env = env
        self.obs_dim = obs_dim
        self.action_kind = "discrete"
        self.action_dim = n_actions
        self.squash = False
        self.spec = spec

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.net(obs)


class _ConstantLogStd(torch.nn.Module):
    def __init__(self, log_std: torch.Tensor):
        super().__init__()
        self.register_buffer("log_std", log_std.detach().clone().float().reshape(-1))

    def forward(self, mean: torch.Tensor, obs: torch.Tensor) -> torch.Tensor:
        return torch.zeros_like(mean) + self.log_std


class _NetLogStd(torch.nn.Module):
    def __init__(self, net: torch.nn.Module, lo: float, hi: float):
        super().__init__()
        self.net = net
        self.lo = lo
        self.hi = hi

    def forward(self, mean: torch.Tensor, obs: torch.Tensor) -> torch.Tensor:
        return torch.clamp(self.net(obs), self.lo, self.hi)


class GaussianPolicy(torch.nn.Module):
    ltlens_env: str
    obs_dim: int
    action_kind: str
    action_dim: int
    squash: bool
    spec: str

    def __init__(self, mean_net: torch.nn.Module, log_std: torch.nn.Module, env: str, obs_dim: int,
                 action_dim: int, squash: bool, spec: str = ""):
        super().__init__()
        self.mean_net = mean_net
        self.log_std = log_std
        self.ltlens_env = env
        self.obs_dim = obs_dim
        self.action_kind = "gaussian"
        self.action_dim = action_dim
        self.squash = squash
        self.spec = spec

    def forward(self, obs: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        mean = self.mean_net(obs)
        return mean, self.log_std(mean, obs)


def discrete(logits_net: torch.nn.Module, env: str, obs_dim: int, n_actions: int, spec: str = ""):
    """A scripted policy whose forward returns the logits of `logits_net`."""
    return torch.jit.script(DiscretePolicy(logits_net.eval(), env, obs_dim, n_actions, spec))


def gaussian(mean_net: torch.nn.Module, log_std, env: str, obs_dim: int, action_dim: int,
             squash: bool = False, spec: str = "", log_std_range: Tuple[float, float] = (-20.0, 2.0)):
    """A scripted diagonal-Gaussian policy: forward returns (mean, log_std), before any tanh."""
    if isinstance(log_std, torch.Tensor):
        head = _ConstantLogStd(log_std)
    else:
        head = _NetLogStd(log_std.eval(), log_std_range[0], log_std_range[1])
    return torch.jit.script(GaussianPolicy(mean_net.eval(), head, env, obs_dim, action_dim, squash, spec))


def save(policy, path: str):
    torch.jit.save(policy, path)


def from_sb3(path: str, algo: str, env: str, spec: str = ""):
    """Wraps a Stable-Baselines3 PPO (Discrete or Box actions) or SAC model with an MlpPolicy."""
    import stable_baselines3 as sb3  # noqa: only on the user's side

    if algo == "ppo":
        model = sb3.PPO.load(path, device="cpu")
        p = model.policy
        features = torch.nn.Flatten() if p.features_extractor is None else p.features_extractor
        body = torch.nn.Sequential(features, p.mlp_extractor.policy_net, p.action_net)
        obs_dim = int(model.observation_space.shape[0])
        if hasattr(model.action_space, "n"):
            return discrete(body, env, obs_dim, int(model.action_space.n), spec)
        return gaussian(body, p.log_std, env, obs_dim, int(model.action_space.shape[0]), False, spec)
    if algo == "sac":
        model = sb3.SAC.load(path, device="cpu")
        actor = model.actor
        latent = torch.nn.Sequential(actor.features_extractor, actor.latent_pi)
        obs_dim = int(model.observation_space.shape[0])
        return gaussian(torch.nn.Sequential(latent, actor.mu), torch.nn.Sequential(latent, actor.log_std),
                        env, obs_dim, int(model.action_space.shape[0]), True, spec)
    raise SystemExit("--algo must be ppo or sac")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="policy file to write (.pt)")
    ap.add_argument("--env", required=True, help="ltlens environment name, e.g. ctf")
    ap.add_argument("--spec", default="", help="the formula the policy was trained for (optional)")
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--module", help="a module saved with torch.save(module, path): obs -> logits or mean")
    src.add_argument("--sb3", help="a Stable-Baselines3 model .zip")
    ap.add_argument("--algo", choices=["ppo", "sac"], help="with --sb3")
    ap.add_argument("--kind", choices=["discrete", "gaussian"], help="with --module")
    ap.add_argument("--obs-dim", type=int, help="with --module")
    ap.add_argument("--action-dim", type=int, help="with --module")
    ap.add_argument("--log-std", type=float, default=0.0, help="with --module --kind gaussian: constant log-std")
    ap.add_argument("--squash", action="store_true", help="with --module --kind gaussian: actions are tanh(sample)")
    a = ap.parse_args(argv)
    if a.sb3:
        if not a.algo:
            ap.error("--sb3 needs --algo ppo|sac")
        policy = from_sb3(a.sb3, a.algo, a.env, a.spec)
    else:
        if not (a.kind and a.obs_dim and a.action_dim):
            ap.error("--module needs --kind, --obs-dim and --action-dim")
        net = torch.load(a.module, map_location="cpu")
        if a.kind == "discrete":
            policy = discrete(net, a.env, a.obs_dim, a.action_dim, a.spec)
        else:
            policy = gaussian(net, torch.full((a.action_dim,), a.log_std), a.env, a.obs_dim, a.action_dim,
                              a.squash, a.spec)
    with torch.no_grad():
        out = policy(torch.zeros(2, policy.obs_dim))
    shape = tuple(out.shape) if isinstance(out, torch.Tensor) else tuple(out[0].shape)
    if shape != (2, policy.action_dim):
        raise SystemExit(f"{a.out}: the actor returns shape {shape} for 2 observations, expected (2, {policy.action_dim})")
    save(policy, a.out)
    print(f"wrote {a.out}: {policy.action_kind} policy for '{policy.ltlens_env}', obs_dim {policy.obs_dim}, "
          f"action_dim {policy.action_dim}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

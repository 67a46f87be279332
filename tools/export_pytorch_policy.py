#!/usr/bin/env python3
"""Wrap a PyTorch actor into an ltlens policy file (docs/policy-files.md).

By default the file is in ltlens's weights-only format: the actor's weights and a description
of the MLP, no code, so that whoever loads it runs nothing of yours. Actors that are not an
MLP of Linear layers with Tanh or ReLU between them need `format="torchscript"`
(`--format torchscript`), a TorchScript file that ltlens checks before it runs.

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
import json
import struct
import sys
from typing import List, Optional, Tuple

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


class NotAnMlp(ValueError):
    pass


def _kind(m) -> str:
    return getattr(m, "original_name", type(m).__name__)


def _flat_layers(m) -> List:
    """The layers of nested Sequentials, in order (scripted or not)."""
    if _kind(m) == "Sequential":
        out = []
        for child in m.children():
            out += _flat_layers(child)
        return out
    return [m]


def _mlp(net) -> Tuple[str, List[Tuple[torch.Tensor, torch.Tensor]]]:
    """(activation, [(weight [in, out], bias [out])]) of Linear layers with one activation kind
    between them; NotAnMlp for anything else."""
    layers = [l for l in _flat_layers(net) if _kind(l) not in ("Flatten", "Identity", "Dropout")]
    linears, activation = [], None
    for k, layer in enumerate(layers):
        kind = _kind(layer)
        expect_linear = k % 2 == 0
        if expect_linear != (kind == "Linear"):
            raise NotAnMlp(f"layer {k} is {kind}; expected {'Linear' if expect_linear else 'Tanh or ReLU'}")
        if kind == "Linear":
            w = layer.weight.detach().float().t().contiguous()
            b = layer.bias.detach().float() if layer.bias is not None else torch.zeros(w.shape[1])
            linears.append((w, b))
        elif kind in ("Tanh", "ReLU") and activation in (None, kind):
            activation = kind
        else:
            raise NotAnMlp(f"layer {k} is {kind}; the weights-only format has Tanh or ReLU, one kind per network")
    if not linears or _kind(layers[-1]) != "Linear":
        raise NotAnMlp("the network must end with a Linear layer")
    return (activation or "Tanh").lower(), linears


def weights_only(policy) -> bytes:
    """The policy in ltlens's weights-only format (NotAnMlp when it cannot be written so)."""
    env, obs_dim, kind, action_dim = policy.ltlens_env, policy.obs_dim, policy.action_kind, policy.action_dim
    log_std = None
    if kind == "discrete":
        activation, linears = _mlp(policy.net)
    else:
        activation, linears = _mlp(policy.mean_net)
        head = policy.log_std
        if hasattr(head, "log_std"):
            log_std = head.log_std.detach().float().reshape(-1)
        else:
            act2, std_linears = _mlp(head.net)
            shared = len(linears) == len(std_linears) and act2 == activation and all(
                torch.equal(a[0], b[0]) and torch.equal(a[1], b[1]) for a, b in zip(linears[:-1], std_linears[:-1]))
            if not shared:
                raise NotAnMlp("the log-std network must share every layer but the last with the mean network")
            (wm, bm), (ws, bs) = linears[-1], std_linears[-1]
            linears = linears[:-1] + [(torch.cat([wm, ws], 1), torch.cat([bm, bs]))]
            log_std = (float(head.lo), float(head.hi))
    inputs = linears[0][0].shape[0]
    tensors, data = {}, bytearray()

    def add(name, t):
        t = t.detach().float().contiguous()
        tensors[name] = {"dtype": "float32", "shape": list(t.shape), "offset": len(data)}
        data.extend(struct.pack("<%df" % t.numel(), *t.reshape(-1).tolist()))
        return name

    layers = [[add(f"w{k}", w), add(f"b{k}", b)] for k, (w, b) in enumerate(linears)]
    model = {"type": "mlp", "activation": activation, "layers": layers,
             "obs_mean": add("obs_mean", torch.zeros(inputs)), "obs_std": add("obs_std", torch.ones(inputs)),
             "obs_clip": 0.0}
    if kind == "gaussian":
        model["log_std"] = {"min": log_std[0], "max": log_std[1]} if isinstance(log_std, tuple) else add("log_std", log_std)
    header = json.dumps({"ltlens_env": env, "obs_dim": obs_dim, "action_kind": kind, "action_dim": action_dim,
                         "squash": bool(policy.squash), "spec": policy.spec, "model": model,
                         "tensors": tensors}).encode()
    return b"ltlens-policy 1\n" + str(len(header)).encode() + b"\n" + header + bytes(data)


def save(policy, path: str, format: str = "weights"):
    """Writes `policy` as `format`: "weights" (no code; the default) or "torchscript"."""
    if format == "torchscript":
        torch.jit.save(policy, path)
    elif format == "weights":
        blob = weights_only(policy)
        with open(path, "wb") as f:
            f.write(blob)
    else:
        raise ValueError(f"unknown format {format!r} (known: weights, torchscript)")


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
    ap.add_argument("--out", required=True, help="policy file to write (.ltp for weights-only, .pt for TorchScript)")
    ap.add_argument("--format", choices=["weights", "torchscript"], default="weights",
                    help="weights (default: no code, safe to share) or torchscript (any actor; code that ltlens checks)")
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
    try:
        save(policy, a.out, a.format)
    except NotAnMlp as e:
        raise SystemExit(f"{a.out}: cannot write the weights-only format ({e}); give --format torchscript")
    print(f"wrote {a.out} ({a.format}): {policy.action_kind} policy for '{policy.ltlens_env}', obs_dim {policy.obs_dim}, "
          f"action_dim {policy.action_dim}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

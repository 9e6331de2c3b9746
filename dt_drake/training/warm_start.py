"""Warm start: a new PPO for one task that begins as a policy trained on another.

The issue's "warm start from a flat policy": the committed flat trot policy (blind observation,
a = [mu, omega]) becomes the first policy of a gap-crossing run (blind + gap distances,
a = [mu, omega, x_off]), so that the run starts from a drive that already trots instead of
from noise.  The new network computes exactly the source's drive on the observations they share:

- observation groups both have (same size) keep their weights and their normalisation; groups
  only the target has (e.g. the gap distances) get zero input weights, normalisation mean 0 and
  variance 1, so they change nothing until training gives them weight;
- the commanded speed, which the target task holds at one value (gap crossing: 1 m/s) where the
  source drew it from a range, is folded into the first layers' biases at that value and gets a
  zero weight and normalisation (v, 1).  Carried over as it is, its running mean and variance
  would move from the source's range onto the one value as training went on, and the policy
  would see a drifting command (flat trot's statistics normalise 1 m/s to -1.37; after 1.9M
  samples of gap training, at the source's count, to -0.48);
- actions are matched by block (mu, omega, x_off) and leg.  Where the two configs scale an
  action differently (flat terrain: omega in [0, f(v_des)]; gaps: [0, 40] rad/s) the output row
  is mapped affinely, u_target = k u_source + c, so both give the same drive value; the
  previous-action inputs get the same map through their normalisation statistics.  An action only
  the target has (x_off) starts at the middle of its range (zero weights and bias).  The map is
  exact for the network's output; only where the source's output lies past the clip at +1 do the
  drives part (the flat policy's omega stops at f(v_des) = 33.3 rad/s, the mapped one goes on up
  to 40).

Everything here but `warm_start` is numpy on the configs, testable without torch or Drake.
"""

from __future__ import annotations

import dataclasses as dc
import math
import pickle

import numpy as np

from dt_drake.core.config import ConfigError
from dt_drake.task import observations
from dt_drake.task.config import omega_upper_bound

BLOCKS = ("mu", "omega", "x_offset")
# VecNormalize's epsilon (SB3's default) and the clip train() gives it: how the source
# normalised an input.
NORM_EPS, NORM_CLIP = 1e-8, 10.0


@dc.dataclass(frozen=True)
class ActionLink:
    """Target action `target` = k * source action `source` + c (source None: a new action)."""

    target: int
    source: int | None
    k: float = 1.0
    c: float = 0.0


def commanded_speed(env_config) -> float:
    """The target task's one commanded speed (a fixed v_des, or a v_des_range of one value): the
    speed at which a flat policy's omega bound f(v_des) is matched."""
    ep = env_config.episode
    if ep.v_des > 0:
        return float(ep.v_des)
    lo, hi = ep.v_des_range
    if lo != hi:
        raise ConfigError(f"warm_start: the target env draws v_des from U[{lo}, {hi}]; a warm "
                          "start matches the source's omega bound at one commanded speed")
    return float(lo)


def action_ranges(env_config, v_des: float) -> dict[str, tuple[float, float]]:
    """{block: (lo, hi)} of an env config's action scaling at commanded speed `v_des`."""
    a = env_config.action
    ranges = {"mu": tuple(a.mu_range),
              "omega": (a.omega_range[0],
                        omega_upper_bound(a, v_des, env_config.episode.v_des_range))}
    if a.size == 12:
        ranges["x_offset"] = tuple(a.x_offset_range)
    return {name: (float(lo), float(hi)) for name, (lo, hi) in ranges.items()}


def action_links(source_env, target_env) -> list[ActionLink]:
    """How each target action derives from the source's (ActionLink per target action)."""
    for which, env in (("source", source_env), ("target", target_env)):
        if env.action.scale != 1.0:
            raise ConfigError(f"warm_start: the {which} env scales its actions (action.scale "
                              f"{env.action.scale:g}); the action map assumes a in [-1, 1]")
    v = commanded_speed(target_env)
    src, tgt = action_ranges(source_env, v), action_ranges(target_env, v)
    links = []
    for b, block in enumerate(BLOCKS):
        if block not in tgt:
            continue
        for leg in range(4):
            j = 4 * b + leg
            if block not in src:
                links.append(ActionLink(j, None))
                continue
            (ls, hs), (lt, ht) = src[block], tgt[block]
            # value = ls + (u + 1)(hs - ls)/2 = lt + (u' + 1)(ht - lt)/2, solved for u'.
            k = (hs - ls) / (ht - lt)
            links.append(ActionLink(j, 4 * b + leg, k, 2 * (ls - lt) / (ht - lt) + k - 1))
    return links


def observation_links(source_env, target_env, links: list[ActionLink]):
    """[(target index, source index or None, k, c)] for every target observation entry: the
    target value is k * source value + c (previous actions follow their action's map; other
    shared groups are copied, k = 1, c = 0; target-only groups have source None)."""
    n_src = source_env.action.size
    n_tgt = target_env.action.size
    src = observations.group_slices(source_env.observation.groups, n_src)
    tgt = observations.group_slices(target_env.observation.groups, n_tgt)
    out = []
    for name, sl in tgt.items():
        idx = range(sl.start, sl.stop)
        if name == "previous_action":
            start = src[name].start if name in src else None
            for i, link in zip(idx, links):
                shared = start is not None and link.source is not None
                out.append((i, start + link.source if shared else None, link.k, link.c))
        elif name in src and (src[name].stop - src[name].start) == len(idx):
            out.extend((i, src[name].start + m, 1.0, 0.0) for m, i in enumerate(idx))
        else:
            out.extend((i, None, 1.0, 0.0) for i in idx)
    return out


def held_inputs(source_env, target_env) -> dict[int, tuple[int, float]]:
    """{target index: (source index, value)} of the shared inputs the target task holds at one
    value: the commanded speed (`commanded_speed`)."""
    src = observations.group_slices(source_env.observation.groups, source_env.action.size)
    tgt = observations.group_slices(target_env.observation.groups, target_env.action.size)
    if "v_des" not in src or "v_des" not in tgt:
        return {}
    return {tgt["v_des"].start: (src["v_des"].start, commanded_speed(target_env))}


def transplant(source: dict, source_env, target_env) -> dict:
    """The target network's arrays from the source's.

    `source`: {"pi": [(W, b)], "vf": [(W, b)], "action": (W, b), "value": (W, b),
    "log_std": array, "obs_mean": array, "obs_var": array}; returns the same keys for the
    target's layout."""
    links = action_links(source_env, target_env)
    obs_links = observation_links(source_env, target_env, links)
    held = held_inputs(source_env, target_env)
    shared = [link for link in obs_links if link[1] is not None and link[0] not in held]
    n_obs = len(obs_links)
    mean, var = np.zeros(n_obs), np.ones(n_obs)
    for i, (s, value) in held.items():  # normalised to 0 at `value`, whatever the updates
        mean[i] = value
    # The source's normalised held inputs, a constant the first layers add to their biases.
    z_held = {s: float(np.clip((value - source["obs_mean"][s])
                               / np.sqrt(source["obs_var"][s] + NORM_EPS), -NORM_CLIP, NORM_CLIP))
              for s, value in held.values()}
    out = {}
    for key in ("pi", "vf"):
        (W_in, b_in), hidden = source[key][0], source[key][1:]
        W_new = np.zeros((W_in.shape[0], n_obs))
        for i, s, _, _ in shared:
            W_new[:, i] = W_in[:, s]
        b_new = b_in.copy()
        for s, z in z_held.items():
            b_new += W_in[:, s] * z
        out[key] = [(W_new, b_new)] + [(W.copy(), b.copy()) for W, b in hidden]
    for i, s, k, c in shared:  # x' = k x + c: the same normalised input
        mean[i] = k * source["obs_mean"][s] + c
        var[i] = k * k * source["obs_var"][s]
    Wa, ba = source["action"]
    W = np.zeros((len(links), Wa.shape[1]))
    b = np.zeros(len(links))
    log_std = np.full(len(links), float(np.mean(source["log_std"])))
    for link in links:
        if link.source is not None:
            W[link.target] = link.k * Wa[link.source]
            b[link.target] = link.k * ba[link.source] + link.c
            log_std[link.target] = source["log_std"][link.source] + math.log(abs(link.k))
    out.update(action=(W, b), value=tuple(a.copy() for a in source["value"]),
               log_std=log_std, obs_mean=mean, obs_var=var)
    return out


def _linears(seq):
    return [m for m in seq if type(m).__name__ == "Linear"]


def _arrays(policy) -> dict:
    def pairs(mods):
        return [(m.weight.detach().numpy().astype(np.float64),
                 m.bias.detach().numpy().astype(np.float64)) for m in mods]

    ex = policy.mlp_extractor
    return {"pi": pairs(_linears(ex.policy_net)), "vf": pairs(_linears(ex.value_net)),
            "action": pairs([policy.action_net])[0], "value": pairs([policy.value_net])[0],
            "log_std": policy.log_std.detach().numpy().astype(np.float64)}


def warm_start(model, venv, source_dir, target_env) -> str:
    """Load the run (or shipped policy) folder `source_dir` into the fresh PPO `model` and its
    VecNormalize `venv`, whose envs run the env config `target_env`; returns a one-line summary.
    ConfigError when the networks differ in depth, width or activation."""
    import torch
    from stable_baselines3 import PPO

    from dt_drake.core import run_folder
    from dt_drake.builders.policy import load_env_config

    policy_zip, stats_path, run = run_folder.policy_files(source_dir)
    source_env = load_env_config(run_folder.read_env_id(run), run / run_folder.ENV_CONFIG)
    try:
        src_policy = PPO.load(str(policy_zip), device="cpu").policy
    except Exception as e:  # a truncated or foreign zip: say which file
        raise ConfigError(f"warm_start: cannot load {policy_zip}: {e}") from None
    src, dst = _arrays(src_policy), _arrays(model.policy)
    for key in ("pi", "vf"):
        shapes = [W.shape[0] for W, _ in src[key]], [W.shape[0] for W, _ in dst[key]]
        if shapes[0] != shapes[1]:
            raise ConfigError(f"warm_start: {policy_zip} has hidden layers {shapes[0]}, "
                              f"this run {shapes[1]}")
    if type(src_policy.activation_fn) is not type(model.policy.activation_fn):
        raise ConfigError(f"warm_start: {policy_zip} uses {src_policy.activation_fn.__name__}, "
                          f"this run {model.policy.activation_fn.__name__}")
    if stats_path is None or not hasattr(venv, "obs_rms"):
        raise ConfigError("warm_start: needs observation normalisation in both runs "
                          f"({source_dir} has {'no' if stats_path is None else 'a'} "
                          "vecnormalize.pkl)")
    with open(stats_path, "rb") as f:
        rms = pickle.load(f).obs_rms
    src.update(obs_mean=np.asarray(rms.mean, float), obs_var=np.asarray(rms.var, float))
    new = transplant(src, source_env, target_env)

    def put(module, W, b):
        module.weight.copy_(torch.as_tensor(W, dtype=module.weight.dtype))
        module.bias.copy_(torch.as_tensor(b, dtype=module.bias.dtype))

    policy = model.policy
    with torch.no_grad():
        for key, seq in (("pi", policy.mlp_extractor.policy_net),
                         ("vf", policy.mlp_extractor.value_net)):
            for module, (W, b) in zip(_linears(seq), new[key]):
                put(module, W, b)
        put(policy.action_net, *new["action"])
        put(policy.value_net, *new["value"])
        policy.log_std.copy_(torch.as_tensor(new["log_std"], dtype=policy.log_std.dtype))
    venv.obs_rms.mean, venv.obs_rms.var = new["obs_mean"], new["obs_var"]
    venv.obs_rms.count = rms.count
    links = action_links(source_env, target_env)
    shared = sum(s is not None for _, s, _, _ in observation_links(source_env, target_env, links))
    return (f"warm start from {policy_zip}: {shared} of {len(new['obs_mean'])} observation "
            f"inputs and {sum(l.source is not None for l in links)} of {len(links)} actions "
            "carried over")

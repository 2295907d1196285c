"""Stable-Baselines3 PPO on the peristalsis training environment (docs/python.md).

Trains on the 2D channel with the protocol of the cross-entropy run of docs/learning.md
("Trained on the fast fidelity": 5 s episodes, viscosity log-uniform in [7.8e-3, 7.8e-1]
Pa·s, initial speed uniform in [0, 10] cm/s), then evaluates the greedy policy as that run's
table does: from 5 cm/s for 10 s at the paper's three viscosities, plateau = the second half.
The fixed 5 cm/s wave (always "keep") is evaluated beside it, and with `--policy` a policy
trained by the cross-entropy method in Rust (`peristalsis train`), acting from Python.

    pip install stable-baselines3
    peristalsis train --iterations 12 --episodes 10 --initial-speed 0:0.1 --seed 1 --out out/cem
    python docs/examples/ppo.py --timesteps 10000 --policy out/cem/policy.json --out out/ppo
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import peristalsis

VISCOSITIES = [7.85e-3, 7.85e-2, 7.85e-1]


def evaluate(act, viscosity: float, duration: float = 10.0, start: float = 0.05) -> dict:
    """One greedy episode from `start` m/s: v_COM over the second half (the plateau of a run),
    the mean speed, and whether the guard stopped it."""
    env = peristalsis.make_env("channel-2d", viscosity=viscosity, initial_speed=start, episode_duration=duration)
    obs, info = env.reset(seed=0)
    rewards, speeds, trip = [], [], None
    while True:
        obs, reward, terminated, truncated, info = env.step(act(obs))
        rewards.append(reward)
        speeds.append(info["v_wave"])
        if terminated or truncated:
            trip = info["guard_trip"]
            break
    half = len(rewards) // 2
    # Each reward is the decision's COM displacement over the episode duration.
    plateau = sum(rewards[half:]) * duration / (len(rewards[half:]) * env.decision_interval)
    return {
        "viscosity": viscosity,
        "v_com_plateau": plateau,
        "v_com_episode": sum(rewards),
        "v_wave_mean": float(np.mean(speeds)),
        "decisions": len(rewards),
        "guard_trip": trip,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=20000, help="PPO decisions to train on (50 per episode)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default="out/ppo")
    parser.add_argument("--policy", help="also evaluate this Rust-trained policy file (peristalsis train)")
    parser.add_argument("--load", help="evaluate a saved PPO model (ppo.zip) instead of training one")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    torch.set_num_threads(1)

    def train_env():
        return Monitor(peristalsis.make_env("channel-2d", initial_speed=(0.0, 0.1)))

    # The reward is m/s over a 5 s episode (~1e-4 per decision): PPO learns on it normalised.
    venv = VecNormalize(DummyVecEnv([train_env]), norm_obs=False, norm_reward=True)
    model = PPO("MlpPolicy", venv, n_steps=500, batch_size=50, n_epochs=10, gamma=0.99, seed=args.seed, verbose=0)
    if args.load:
        model = PPO.load(args.load)
    started = time.time()
    curve = []
    done = model.num_timesteps if args.load else 0
    while done < args.timesteps and not args.load:
        model.learn(total_timesteps=500, reset_num_timesteps=False)
        done = model.num_timesteps
        returns = [e["r"] for e in model.ep_info_buffer]
        curve.append({"timesteps": done, "mean_return": float(np.mean(returns)) if returns else float("nan")})
        print(f"{done:6d} decisions  mean episode v_COM of the last {len(returns)} episodes "
              f"{100 * curve[-1]['mean_return']:.3f} cm/s  ({time.time() - started:.0f} s)", flush=True)
    if not args.load:
        model.save(os.path.join(args.out, "ppo"))

    def ppo(obs):
        return int(model.predict(obs, deterministic=True)[0])

    evaluation = {
        "ppo": [evaluate(ppo, mu) for mu in VISCOSITIES],
        "fixed 5 cm/s": [evaluate(lambda obs: 1, mu) for mu in VISCOSITIES],
    }
    if args.policy:
        cem = peristalsis.load_policy(args.policy)
        evaluation["cross-entropy"] = [evaluate(cem.act, mu) for mu in VISCOSITIES]
    result = {"timesteps": done, "train_seconds": time.time() - started, "curve": curve, "evaluation": evaluation}
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump(result, f, indent=2)
    for name, rows in evaluation.items():
        for r in rows:
            print(f"{name:>13}  μ = {r['viscosity']:.2e}  v_COM plateau {100 * r['v_com_plateau']:.3f} cm/s  "
                  f"v_WAVE mean {100 * r['v_wave_mean']:.2f} cm/s  guard: {r['guard_trip'] or '-'}")


if __name__ == "__main__":
    main()

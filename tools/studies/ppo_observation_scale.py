"""PPO with raw against normalized observations: the same budget, seeds and settings.

    pip install torch==2.13.0 -e ".[rl,examples]"
    python tools/studies/ppo_observation_scale.py --timesteps 100000 --seeds 0 1 \
        --out runs/ppo-scale

Trains ``examples/train_ppo.py``'s PPO (same network, hyperparameters and environment options)
once per scale and seed, for a fixed number of environment steps, and writes
``OUT/progress.csv`` (one row per finished training episode: scale, seed, timesteps, return,
reached_goal), ``OUT/summary.json`` (each scale's mean return and goal share over the last
quarter of the budget, per seed) and ``OUT/learning-curves.png``. docs/rl.md quotes the run.
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env

import herdphys.envs  # noqa: F401 (registers herdphys/Herding-v0)

OPTIONS = {"action": "leader", "action_repeat": 20, "reward": {"danger": 0.05}}
"""examples/train_ppo.py's environment options."""
SCALES = ("raw", "normalized")


class Episodes(BaseCallback):
    """Collects every finished training episode's return and whether it reached the goal."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: list[tuple[int, float, int]] = []

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            metrics, episode = info.get("metrics"), info.get("episode")
            if metrics is not None and episode is not None:
                self.rows.append((self.num_timesteps, float(episode["r"]),
                                  int(metrics["reached_goal"])))
        return True


def train(world: str, scale: str, seed: int, timesteps: int, envs: int
          ) -> tuple[list[tuple[int, float, int]], float]:
    env = make_vec_env("herdphys/Herding-v0", n_envs=envs, seed=seed,
                       env_kwargs={"world": world, **OPTIONS, "observation_scale": scale})
    model = PPO("MlpPolicy", env, n_steps=512, batch_size=256, n_epochs=10, gamma=0.99,
                gae_lambda=0.95, learning_rate=3e-4, ent_coef=0.0, seed=seed, device="cpu",
                policy_kwargs={"net_arch": [64, 64], "log_std_init": -1.0}, verbose=0)
    episodes = Episodes()
    start = time.perf_counter()
    model.learn(total_timesteps=timesteps, callback=episodes)
    env.close()
    return episodes.rows, time.perf_counter() - start


def plot(rows: list[dict[str, object]], timesteps: int, png: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    edges = np.linspace(0, timesteps, 21)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 3.6), dpi=120)
    for colour, scale in zip(("C0", "C1"), SCALES, strict=True):
        for seed in sorted({r["seed"] for r in rows}):
            mine = [r for r in rows if r["scale"] == scale and r["seed"] == seed]
            steps = np.array([float(r["timesteps"]) for r in mine])
            returns = np.array([float(r["return"]) for r in mine])
            goals = np.array([float(r["reached_goal"]) for r in mine])
            bins = np.digitize(steps, edges)
            centres, mean_return, mean_goal = [], [], []
            for b in range(1, len(edges)):
                inside = bins == b
                if inside.any():
                    centres.append(0.5 * (edges[b - 1] + edges[b]))
                    mean_return.append(returns[inside].mean())
                    mean_goal.append(goals[inside].mean())
            label = f"{scale}, seed {seed}"
            ax.plot(centres, mean_return, color=colour, alpha=0.8, label=label)
            ax2.plot(centres, mean_goal, color=colour, alpha=0.8, label=label)
    ax.set_xlabel("environment steps")
    ax.set_ylabel("mean episode return")
    ax2.set_xlabel("environment steps")
    ax2.set_ylabel("share of episodes reaching the goal")
    ax2.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=7)
    fig.suptitle("PPO on rl-bend: raw against normalized observations")
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="worlds/rl-bend.yaml")
    parser.add_argument("--timesteps", type=int, default=100_000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--envs", type=int, default=4)
    parser.add_argument("--out", type=Path, default=Path("runs/ppo-scale"))
    parser.add_argument("--png", type=Path, default=None)
    args = parser.parse_args()
    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    rows: list[dict[str, object]] = []
    summary: dict[str, dict[str, object]] = {}
    for seed in args.seeds:
        for scale in SCALES:
            episodes, wall = train(args.world, scale, seed, args.timesteps, args.envs)
            rows += [{"scale": scale, "seed": seed, "timesteps": t, "return": r,
                      "reached_goal": g} for t, r, g in episodes]
            late = [(r, g) for t, r, g in episodes if t > 0.75 * args.timesteps]
            summary.setdefault(scale, {})[str(seed)] = {
                "episodes": len(episodes), "wall_seconds": round(wall, 1),
                "late_mean_return": round(float(np.mean([r for r, _ in late])), 1)
                if late else None,
                "late_goal_share": round(float(np.mean([g for _, g in late])), 3)
                if late else None}
            print(scale, seed, summary[scale][str(seed)], flush=True)
    with (args.out / "progress.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, ["scale", "seed", "timesteps", "return", "reached_goal"])
        writer.writeheader()
        writer.writerows(rows)
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2))
    plot(rows, args.timesteps, args.png or args.out / "learning-curves.png")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

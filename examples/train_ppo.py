"""Train a herding policy with stable-baselines3's PPO, save it as a herdphys controller.

    pip install -e ".[rl,examples]"         # gymnasium, pettingzoo, stable-baselines3, torch
    python examples/train_ppo.py --world worlds/rl-bend.yaml --minutes 25 --out runs/ppo

Writes into ``--out``: ``policy.npz`` (the actor, for ``controller: {method: policy, file:
...}``), ``ppo.zip`` (the whole SB3 model), ``progress.csv`` (one row per finished training
episode) and ``learning-curve.png``. Then ``examples/evaluate.py`` compares the policy with
Method 1 on held-out seeds. See docs/rl.md for what the numbers were.
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path

import gymnasium
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env

import herdphys.envs  # noqa: F401 (registers herdphys/Herding-v0)
from herdphys.envs.options import options_to_dict, parse_options
from herdphys.envs.policies import export_sb3

OPTIONS = {"action": "leader", "action_repeat": 20, "reward": {"danger": 0.05}}
"""The environment as trained: the leader's velocity, each action held for 20 s, and cows in
danger weighed five times the default (a first run with the default weights let them in)."""


class Budget(BaseCallback):
    """Logs every finished episode and stops training when the wall-clock budget is spent."""

    def __init__(self, seconds: float, log: Path) -> None:
        super().__init__()
        self.seconds = seconds
        self.start = time.perf_counter()
        self.log = log.open("w", newline="")
        self.writer = csv.writer(self.log)
        self.writer.writerow(["timesteps", "wall_s", "return", "reached_goal", "time_to_goal",
                              "fraction_outside_bounds", "danger_cow_seconds"])

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            metrics = info.get("metrics")
            episode = info.get("episode")
            if metrics is None or episode is None:
                continue
            self.writer.writerow([
                self.num_timesteps, round(time.perf_counter() - self.start, 1),
                round(float(episode["r"]), 3), int(metrics["reached_goal"]),
                metrics["time_to_goal"], metrics["fraction_outside_bounds"],
                metrics["danger_cow_seconds"]])
        self.log.flush()
        return time.perf_counter() - self.start < self.seconds

    def _on_training_end(self) -> None:
        self.log.close()


def plot(progress: Path, png: Path, title: str, repeat: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = list(csv.DictReader(progress.open()))
    steps = np.array([float(r["timesteps"]) for r in rows])
    returns = np.array([float(r["return"]) for r in rows])
    goals = np.array([float(r["reached_goal"]) for r in rows])
    window = max(1, min(20, len(rows) // 5))
    kernel = np.ones(window) / window
    fig, ax = plt.subplots(figsize=(7, 3.6), dpi=120)
    ax.plot(steps, returns, ".", color="0.7", ms=3, label="episode return")
    if len(rows) >= window:
        ax.plot(steps[window - 1:], np.convolve(returns, kernel, "valid"), color="C0",
                label=f"mean of {window}")
    ax.set_xlabel(f"environment steps (one step = {repeat} s of simulation)")
    ax.set_ylabel("return")
    ax2 = ax.twinx()
    if len(rows) >= window:
        ax2.plot(steps[window - 1:], np.convolve(goals, kernel, "valid"), color="C2",
                 label="share reaching the goal")
    ax2.set_ylim(-0.02, 1.02)
    ax2.set_ylabel("share reaching the goal", color="C2")
    ax.set_title(title)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="worlds/rl-bend.yaml")
    parser.add_argument("--out", type=Path, default=Path("runs/ppo"))
    parser.add_argument("--minutes", type=float, default=25.0)
    parser.add_argument("--timesteps", type=int, default=2_000_000)
    parser.add_argument("--envs", type=int, default=4)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--action-repeat", type=int, default=OPTIONS["action_repeat"],
                        help="simulation steps each action is held for")
    parser.add_argument("--png", type=Path, default=None,
                        help="where the learning curve goes (default: OUT/learning-curve.png)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    env_options = {**OPTIONS, "action_repeat": args.action_repeat}
    options = parse_options(env_options)

    env = make_vec_env("herdphys/Herding-v0", n_envs=args.envs, seed=args.seed,
                       env_kwargs={"world": args.world, **env_options})
    model = PPO("MlpPolicy", env, n_steps=512, batch_size=256, n_epochs=10, gamma=0.99,
                gae_lambda=0.95, learning_rate=3e-4, ent_coef=0.0, seed=args.seed,
                device="cpu", policy_kwargs={"net_arch": [64, 64], "log_std_init": -1.0},
                verbose=0)
    budget = Budget(args.minutes * 60.0, args.out / "progress.csv")
    start = time.perf_counter()
    model.learn(total_timesteps=args.timesteps, callback=budget)
    wall = time.perf_counter() - start
    model.save(args.out / "ppo.zip")
    export_sb3(model, options, args.out / "policy.npz", world=str(args.world),
               timesteps=int(model.num_timesteps), wall_seconds=round(wall, 1),
               trainer="stable-baselines3 PPO")
    (args.out / "options.json").write_text(json.dumps(options_to_dict(options), indent=2))
    plot(args.out / "progress.csv", args.png or args.out / "learning-curve.png",
         f"PPO on {Path(args.world).stem}: {model.num_timesteps} steps in {wall / 60:.0f} min",
         args.action_repeat)
    print(f"trained {model.num_timesteps} steps in {wall:.0f} s; wrote {args.out}/policy.npz")
    gymnasium.registry.pop("herdphys/Herding-v0", None)


if __name__ == "__main__":
    main()

"""Write the shipped controller's card: ``policy/CARD.md`` and ``policy/learning_curve.png``.

``python -m saytap_eval.sim.card TRAIN_DIR`` copies the trained weights into ``policy/``, draws the
learning curve from ``progress.csv``, runs the controller benchmark and writes the card.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import pandas as pd

from ..paths import policy_dir


def learning_curve(progress: pd.DataFrame, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(12, 3.2))
    x = progress["env_steps"] / 1e6
    for a, col, label in ((ax[0], "step_reward", "reward per step"), (ax[1], "contact_agreement", "contact agreement"),
                          (ax[2], "mean_episode_len", "mean episode length (steps)")):
        a.plot(x, progress[col], lw=1)
        a.plot(x, progress[col].rolling(20, min_periods=1).mean(), lw=2)
        a.set_xlabel("environment steps (millions)")
        a.set_title(label, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_card(train_dir: Path, seeds: int = 3, seconds: float = 10.0) -> Path:
    from .bench import benchmark_table, run_benchmark
    from .policy import MLPPolicy

    dest = policy_dir()
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy(train_dir / "policy.pt", dest / "policy.pt")
    meta = json.loads((train_dir / "meta.json").read_text())
    progress = pd.read_csv(train_dir / "progress.csv")
    progress.to_csv(dest / "progress.csv", index=False)
    learning_curve(progress, dest / "learning_curve.png")
    df = run_benchmark(MLPPolicy(dest / "policy.pt"), seeds=seeds, seconds=seconds)
    df.to_csv(dest / "benchmark.csv", index=False)
    table = benchmark_table(df)
    last = progress.tail(20).mean(numeric_only=True)
    text = f"""# Controller card

PPO-trained contact-pattern controller for the toolkit's simulated Unitree A1 (paper Sec. 3.2, App. B-D).
Weights: `policy.pt` (actor MLP 65 -> [512, 256, 128] -> 12, ELU, used through the double pass).

## Training
- iterations: {meta['iterations']}; environment steps: {meta['env_steps']:,} ({meta['num_envs']} robots x 24 steps per iteration)
- wall time: {meta['wall_s'] / 60:.1f} min on {meta['machine']} (CPU only), torch threads {meta['torch_threads']}
- PPO (rsl-rl-lib 5.5.1, legged_gym settings): `{json.dumps(meta['ppo'])}`
- environment: `{json.dumps(meta['config'])}`
- last 20 iterations: reward/step {last['step_reward']:.4f}, contact agreement (stochastic policy) {last['contact_agreement']:.3f},
  mean episode length {last['mean_episode_len']:.0f} steps of 1000

![learning curve](learning_curve.png)

## Benchmark (`saytap-eval bench-controller`, deterministic policy, {seeds} seeds, {seconds:g} s each)
Goal: contact agreement >= 0.9, mean |vx - command| <= 0.1 m/s after the first second, no falls.

{table}
"""
    (dest / "CARD.md").write_text(text)
    return dest / "CARD.md"


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("train_dir")
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args()
    print(write_card(Path(args.train_dir), seeds=args.seeds))

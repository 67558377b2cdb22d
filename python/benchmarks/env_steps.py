"""Env-steps per second of the Rust-batched VecProbeForceEnv and of a Gymnasium SyncVectorEnv.

Usage: ``python python/benchmarks/env_steps.py [--steps 600] [--n 1 2]``. Every configuration
runs the same default episodes (300 ticks after an approach inside reset, auto-reset
included) with a zero action (hold), so both count the same physics. One env step is one
100 Hz control tick = 10 physics steps of 1 ms.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

from probesim.envs import ProbeForceEnv, VecProbeForceEnv


def measure(env: gym.vector.VectorEnv, n: int, steps: int) -> float:
    """Env-steps/s over ``steps`` vector steps after a seeded reset (reset time excluded)."""
    env.reset(seed=0)
    actions = np.zeros((n, 1), np.float32)
    start = time.perf_counter()
    for _ in range(steps):
        env.step(actions)
    return n * steps / (time.perf_counter() - start)


def reset_time(repeats: int = 5) -> float:
    """Mean wall time (s) of one reset: draw, model build and the approach."""
    env = ProbeForceEnv()
    start = time.perf_counter()
    for seed in range(repeats):
        env.reset(seed=seed)
    return (time.perf_counter() - start) / repeats


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=600, help="vector steps per measurement")
    parser.add_argument("--n", type=int, nargs="+", default=[1, 2], help="numbers of sub-environments")
    args = parser.parse_args()
    print(f"reset (build + approach): {reset_time() * 1e3:.1f} ms")
    for n in args.n:
        rust = VecProbeForceEnv(n)
        sync = gym.vector.SyncVectorEnv([lambda: ProbeForceEnv() for _ in range(n)])
        print(f"n={n}: VecProbeForceEnv {measure(rust, n, args.steps):8.0f} env-steps/s")
        print(f"n={n}: SyncVectorEnv    {measure(sync, n, args.steps):8.0f} env-steps/s")


if __name__ == "__main__":
    main()

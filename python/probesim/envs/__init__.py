"""Gymnasium environments: force control of a probe PSM on randomised soft tissue.

``ProbeForceEnv`` (registered as ``probesim/ProbeForce-v0``) is one episode of: the thesis
approach to the target force (inside ``reset``), then a slide along a path on a sponge whose
stiffness (kLST, kMT), friction (kDF) and sensor noise are drawn per episode from the ranges
given to the constructor. ``VecProbeForceEnv`` steps ``num_envs`` of them in parallel in Rust
(rayon threads, GIL released) behind Gymnasium's ``VectorEnv`` API.

Observation (float32, finite bounds): ``[filtered force (N), target force (N), force error
(N), tip height above the sponge's top (m), tip z-velocity (m/s), previous action...]``.
Action in ``[-1, 1]``: mode ``"position"`` (1-d) moves the commanded tip height by
``-max_dz * a`` per tick (a > 0 presses); mode ``"gains"`` (2-d) scales the thesis PI gains
by ``gain_scale ** a``. Reward ``-|F - F*|`` (ground-truth contact force) plus the shaping terms
reported in ``info`` (``reward_force_error``, ``reward_action_rate``, ``reward_termination``).

Keyword arguments are the fields of the Rust ``ProbeForceEnvConfig`` (``k_lst=(0.3, 1.0)``,
``target_force=2.0``, ``max_episode_steps=300``, ...); a range given as one number is fixed.

Seeding follows Gymnasium: ``reset(seed=s)`` restarts the episode stream from ``s``;
``reset()`` continues it (the first unseeded reset draws a seed from ``np_random``). A
``SyncVectorEnv`` of these seeded with ``s`` and a ``VecProbeForceEnv`` reset with ``s`` give
identical trajectories (sub-environment ``i`` gets ``s + i``).
"""

from __future__ import annotations

import json
from typing import Any, Optional, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from probesim import _probesim

__all__ = ["ProbeForceEnv", "VecProbeForceEnv", "ENV_ID", "register_envs"]

#: The Gymnasium id of :class:`ProbeForceEnv`.
ENV_ID = "probesim/ProbeForce-v0"

_RANGE_FIELDS = ("target_force", "k_lst", "k_mt", "friction", "noise_std")
_SEED_LIMIT = 2**63


def _config_json(mode: str, config: dict[str, Any]) -> str:
    """The core's JSON configuration: a scalar range becomes ``[v, v]``; tuples become lists."""
    out: dict[str, Any] = {"mode": mode}
    for key, value in config.items():
        if key in _RANGE_FIELDS and np.isscalar(value):
            value = [float(value), float(value)]  # type: ignore[arg-type]
        elif isinstance(value, (tuple, np.ndarray)):
            value = np.asarray(value).tolist()
        out[key] = value
    return json.dumps(out)


def _spaces(core: Any) -> tuple[spaces.Box, spaces.Box]:
    observation = spaces.Box(core.obs_low, core.obs_high, dtype=np.float32)
    action = spaces.Box(-1.0, 1.0, shape=(core.action_dim,), dtype=np.float32)
    return observation, action


class ProbeForceEnv(gym.Env[np.ndarray, np.ndarray]):
    """One probe pressing and sliding on a randomised sponge; see the module documentation."""

    metadata = {"render_modes": [], "render_fps": 100}

    def __init__(self, render_mode: Optional[str] = None, mode: str = "position", **config: Any) -> None:
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported (this environment does not render)")
        self.render_mode = render_mode
        self._core = _probesim.ProbeForceEnvCore(_config_json(mode, config))
        #: The full validated configuration (defaults filled in).
        self.config: dict[str, Any] = json.loads(self._core.config_json)
        self.observation_space, self.action_space = _spaces(self._core)
        self._core_seeded = False

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Draws a tissue, builds the scene and approaches the target force."""
        super().reset(seed=seed)
        if options:
            raise ValueError(f"reset options are not supported, got {sorted(options)}")
        if seed is not None:
            core_seed: Optional[int] = int(seed) % _SEED_LIMIT
        elif not self._core_seeded:
            core_seed = int(self.np_random.integers(0, _SEED_LIMIT))
        else:
            core_seed = None
        self._core_seeded = True
        obs, info = self._core.reset(core_seed)
        return obs, info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """One 100 Hz control tick (10 physics steps)."""
        a = np.ascontiguousarray(action, dtype=np.float64).reshape(-1)
        return self._core.step(a)

    def render(self) -> None:
        """No rendering (``render_mode`` is always ``None``)."""
        return None


class VecProbeForceEnv(VectorEnv[np.ndarray, np.ndarray, np.ndarray]):
    """``num_envs`` :class:`ProbeForceEnv` stepped in parallel in Rust.

    Auto-reset is Gymnasium's ``NEXT_STEP`` mode: the step after a sub-environment's episode
    ended resets it (its action is ignored, reward 0); ``info["_autoreset"]`` marks those.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int, mode: str = "position", **config: Any) -> None:
        self._core = _probesim.VecProbeForceEnvCore(int(num_envs), _config_json(mode, config))
        self.num_envs = int(num_envs)
        # One single-env core for the spaces and the filled-in configuration (cheap: no scene yet).
        single = _probesim.ProbeForceEnvCore(_config_json(mode, config))
        self.config: dict[str, Any] = json.loads(single.config_json)
        self.single_observation_space, self.single_action_space = _spaces(single)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Resets every sub-environment; sub-environment ``i`` is seeded ``seed + i``."""
        if options:
            raise ValueError(f"reset options are not supported, got {sorted(options)}")
        if seed is not None and not isinstance(seed, (int, np.integer)):
            raise TypeError(f"seed must be an int or None, got {type(seed).__name__}")
        obs, infos = self._core.reset(None if seed is None else int(seed) % _SEED_LIMIT)
        return obs, self._merge(infos)

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Steps all sub-environments (actions of shape ``(num_envs, action_dim)``)."""
        a = np.ascontiguousarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        obs, rewards, terminated, truncated, infos, autoreset = self._core.step(a)
        info = self._merge(infos)
        info["_autoreset"] = autoreset
        return obs, rewards, terminated, truncated, info

    def _merge(self, infos: list[dict[str, Any]]) -> dict[str, Any]:
        merged: dict[str, Any] = {}
        for i, single in enumerate(infos):
            merged = self._add_info(merged, single, i)
        return merged


def register_envs() -> None:
    """Registers ``probesim/ProbeForce-v0`` with Gymnasium (idempotent)."""
    if ENV_ID not in gym.registry:
        # No TimeLimit wrapper: the environment truncates itself at its own max_episode_steps.
        gym.register(id=ENV_ID, entry_point="probesim.envs:ProbeForceEnv", nondeterministic=False)


register_envs()

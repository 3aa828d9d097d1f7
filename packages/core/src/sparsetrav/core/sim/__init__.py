"""Simulation backends behind one interface (:class:`SimBackend`)."""

from sparsetrav.core.sim.backend import EnvIds, SimBackend, SimConfig
from sparsetrav.core.sim.cpu import CpuBackend, apply_sim_config
from sparsetrav.core.sim.device import device_scope
from sparsetrav.core.sim.layout import LayoutError, ModelLayout


def make_backend(model, num_envs: int, cfg: SimConfig) -> SimBackend:
    """The backend ``cfg.backend`` names; the warp one imports mujoco_warp only when chosen."""
    if cfg.backend == "warp":
        from sparsetrav.core.sim.warp_backend import WarpBackend

        return WarpBackend(model, num_envs, cfg)
    return CpuBackend(model, num_envs, cfg)


__all__ = ["CpuBackend", "EnvIds", "LayoutError", "ModelLayout", "SimBackend", "SimConfig",
           "apply_sim_config", "device_scope", "make_backend"]

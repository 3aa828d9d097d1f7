"""What the PM-01 builder builds: the model's options (hooks, lidar, friction, time step)."""

from __future__ import annotations

from dataclasses import dataclass, field

from .e1r_mount import E1RMount
from .hooks import HookGeometry


@dataclass(frozen=True)
class PM01ModelConfig:
    """What to build. Lengths in m, friction coefficients dimensionless."""

    with_hooks: bool = True
    """Hook plates at the forearm ends (False: bare forearms, no hand colliders)."""
    with_lidar: bool = True
    """The E1R body, collider and ``lidar`` site on the head."""
    hook: HookGeometry = field(default_factory=HookGeometry)
    mount: E1RMount = field(default_factory=E1RMount)
    timestep_s: float = 0.005
    """Physics step, s (200 Hz, the project's choice; the vendor MJCF uses 0.002)."""
    robot_friction: tuple[float, float, float] = (1.0, 0.005, 0.0001)
    """Sliding, torsional, rolling friction of robot colliders (vendor S2)."""
    hook_friction: tuple[float, float, float] = (0.5, 0.005, 0.0001)
    """Friction of the hook plates, steel on a steel bar."""
    with_limb_capsules: bool = True
    """World-only capsules on thighs, shanks and arms (see module docstring)."""
    with_visuals: bool = True
    """Visual copies of the colliders in groups 1/2 so a viewer shows the robot."""

    def __post_init__(self) -> None:
        if self.timestep_s <= 0.0:
            raise ValueError(f"PM01ModelConfig.timestep_s must be > 0 s, got {self.timestep_s}")
        for name in ("robot_friction", "hook_friction"):
            value = getattr(self, name)
            if len(value) != 3 or min(value) < 0.0:
                raise ValueError(
                    f"PM01ModelConfig.{name} must be 3 non-negative coefficients "
                    f"(sliding, torsional, rolling), got {value}"
                )

"""Teacher training settings: the env, rsl-rl's PPO and the runner, as one dataclass tree."""

from __future__ import annotations

from dataclasses import dataclass, field

from sparsetrav.core.learn import symmetry as sym
from sparsetrav.core.learn.exploration import ExplorationConfig, algorithm_config


@dataclass(frozen=True)
class PPOConfig:
    """rsl-rl PPO settings.

    A fixed learning rate by default. rsl-rl's adaptive schedule (1e-3, desired
    KL 0.01) reacts to each mini-batch's KL and at these batch sizes sits at its
    floor, 1e-5, where nothing is learnt: one update (5 epochs × 4 mini-batches,
    256 envs × 24 steps) moves the policy by a KL of 0.003 at 1e-5, 0.010 at
    1e-4 and 0.025 at 3e-4 (over the whole update). ``schedule=adaptive`` is
    still available, e.g. for larger batches.
    """

    learning_rate: float = 3e-4
    num_learning_epochs: int = 5
    num_mini_batches: int = 4
    clip_param: float = 0.2
    gamma: float = 0.99
    lam: float = 0.95
    entropy_coef: float = 0.002
    value_loss_coef: float = 1.0
    max_grad_norm: float = 1.0
    desired_kl: float = 0.01
    schedule: str = "fixed"


@dataclass(frozen=True)
class PolicyConfig:
    # Small enough that a checkpoint with its optimizer state stays < 5 MB (committable).
    actor_hidden: tuple[int, ...] = (256, 128, 128)
    critic_hidden: tuple[int, ...] = (256, 128, 128)
    activation: str = "elu"
    # 1.0 x action scale 0.25 rad on 23 joints does not come down in training and topples
    # the standing robot; 0.5 keeps exploring.
    init_std: float = 0.5
    obs_normalization: bool = True
    # Teachers are privileged: no lidar; the student gets it at distillation.
    obs_groups: tuple[str, ...] = ("proprio", "command", "privileged")
    # Groups only the critic reads, after obs_groups; "critic_state" (episode timers and
    # flags) also makes the env emit it (env.critic_state). The actor is unchanged.
    critic_extra_groups: tuple[str, ...] = ()


@dataclass(frozen=True)
class TrainConfig:
    task: str = ""
    """The registered task to train; required to build an env (``sparsetrav train TASK``
    sets it; core has no default task)."""
    num_envs: int = 256
    iterations: int = 100
    seed: int = 0
    num_steps_per_env: int = 24  # rollout length per iteration [control steps]
    save_interval: int = 25  # iterations between checkpoints
    ppo: PPOConfig = field(default_factory=PPOConfig)
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    # Bounds / schedule of the action std (core.learn.exploration); off by default.
    exploration: ExplorationConfig = field(default_factory=ExplorationConfig)
    # Left/right mirror augmentation / loss through rsl-rl (core.learn.symmetry); off.
    symmetry: sym.SymmetryConfig = field(default_factory=sym.SymmetryConfig)
    task_overrides: tuple[str, ...] = ("lidar=false",)  # applied to the task config
    env_overrides: tuple[str, ...] = ()  # applied to EnvConfig

    def __post_init__(self) -> None:
        if self.num_envs < 1 or self.iterations < 1 or self.num_steps_per_env < 1:
            raise ValueError("num_envs, iterations and num_steps_per_env must be >= 1")

    def env_overrides_for_make_env(self) -> list[str]:
        """The ``task.``/``env.`` overrides ``make_env`` takes to build this run's env."""
        critic_state = (["env.critic_state=true"]
                        if "critic_state" in self.policy.critic_extra_groups else [])
        return ([f"task.{o}" for o in self.task_overrides]
                + [f"env.{o}" for o in self.env_overrides] + critic_state)

    @classmethod
    def smoke(cls, obs_groups: tuple[str, ...] = ("proprio", "command", "privileged"),
              **fields) -> TrainConfig:
        """A tiny config for checking that PPO runs on a task (tests, plugin authors)."""
        return cls(num_steps_per_env=8, save_interval=100,
                   ppo=PPOConfig(num_learning_epochs=1, num_mini_batches=2),
                   policy=PolicyConfig(actor_hidden=(32, 32), critic_hidden=(32, 32),
                                       obs_groups=tuple(obs_groups)), **fields)

    def rsl_rl(self) -> dict:
        """The runner/algorithm dict rsl-rl's OnPolicyRunner takes."""
        p = self.policy
        groups = list(p.obs_groups)
        return {
            "num_steps_per_env": self.num_steps_per_env,
            "save_interval": self.save_interval,
            "seed": self.seed,
            "logger": "tensorboard",
            "run_name": self.task,
            "obs_groups": {"actor": groups, "critic": groups + list(p.critic_extra_groups)},
            "actor": {"class_name": "MLPModel", "hidden_dims": list(p.actor_hidden),
                      "activation": p.activation, "obs_normalization": p.obs_normalization,
                      "distribution_cfg": {"class_name": "GaussianDistribution",
                                           "init_std": p.init_std}},
            "critic": {"class_name": "MLPModel", "hidden_dims": list(p.critic_hidden),
                       "activation": p.activation, "obs_normalization": p.obs_normalization},
            "algorithm": {"class_name": "PPO", **self.ppo.__dict__,
                          **algorithm_config(self.exploration),
                          **sym.algorithm_config(self.symmetry)},
            "multi_gpu": None,
        }


def load_train_config(path, task: str) -> TrainConfig:
    """A TrainConfig YAML (a preset under ``configs/train/`` or a run's ``config.yaml``) as
    the base of a new run of ``task``; keys it lacks keep their defaults."""
    from sparsetrav.core.config import ConfigError, load_yaml

    cfg = load_yaml(TrainConfig, path)
    if cfg.task != task:
        raise ConfigError(str(path), f"a config for task {cfg.task!r}, not {task!r}")
    return cfg


"""The vectorized environment: a :class:`Task` on the backend, as an ``rsl_rl.env.VecEnv``.

One ``step(actions)`` (DESIGN, "Data flow of one control step"): actions →
joint targets (default + scale · action; held joints stay at default) → the
actuation pipeline over 4 physics substeps → interval disturbances → sensors
(lidar at 10 Hz, held between refreshes) → rewards (the shared base block +
the task's block) → terminations (time-out vs failure) → curriculum update and
auto-reset of finished envs → observations. ``extras["time_outs"]`` marks
time-outs for bootstrapping (an episode ended by its success, ``end_on_success``,
is a termination, not a time-out); ``extras["log"]`` carries per-episode reward
terms, termination counts and curriculum levels.
"""

from __future__ import annotations

import dataclasses
import functools
import types
from typing import ClassVar

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from sparsetrav.core.actuation import ActuationPipeline
from sparsetrav.core.actuation.torque_limit import check_model_names
from sparsetrav.core.config import apply_overrides
from sparsetrav.core.env.action_scale import action_scales
from sparsetrav.core.env.balance_assist import BalanceAssist
from sparsetrav.core.env.base_rewards import BASE_REWARD_ALIASES, base_reward_block
from sparsetrav.core.env.curriculum import CurriculumConfig, LevelCurriculum
from sparsetrav.core.env.history import FrameHistory
from sparsetrav.core.env.mirror import EnvMirror
from sparsetrav.core.env.observations import evaluate_observations
from sparsetrav.core.env.proprio import proprio_frame
from sparsetrav.core.env.randomization import (
    Disturbances,
    DomainRandomizationConfig,
    apply_reset_actuation,
    apply_startup,
)
from sparsetrav.core.env.reward_terms import RewardTermConfig, build_terms
from sparsetrav.core.env.rewards import RewardManager
from sparsetrav.core.env.task import Task
from sparsetrav.core.env.term_env import TermEnv
from sparsetrav.core.plugins import Registry, get_registry
from sparsetrav.core.sim import SimConfig, make_backend
from sparsetrav.core.sim.actuated import ActuatedRobot
from sparsetrav.core.sim.device import device_scope
from sparsetrav.core.sysid.extension import load_extension

ACTION_CLIP = 10.0  # raw policy outputs beyond this are clipped (before scaling)


@dataclasses.dataclass(frozen=True)
class EnvConfig:
    num_envs: int = 64
    seed: int = 0
    sim: SimConfig = dataclasses.field(default_factory=SimConfig)
    randomization: DomainRandomizationConfig = dataclasses.field(
        default_factory=DomainRandomizationConfig)
    # The curriculum rule of this run; None: the task's (TaskConfig.curriculum). make_env
    # starts from the task's, so env.curriculum.<field>=V changes one field of it.
    curriculum: CurriculumConfig | None = None
    # The base reward block, name -> term (core.env.base_rewards), in the order logged.
    rewards: dict[str, RewardTermConfig] = dataclasses.field(default_factory=base_reward_block)
    model_extension: str = ""  # a sysid fitted.yaml applied to actuation and model ("" = none)
    # Emit the task's critic-only observation groups ("critic_state": time left, progress
    # at stake, the task's episode state); the actor and the student never read them.
    critic_state: bool = False
    # Registered torque-limit models added after the robot's actuation stages, by name, and
    # "<model>.<field>=<value>" on their params (sparsetrav.core.actuation.torque_limit).
    actuator_models: tuple[str, ...] = ()
    actuator_model_overrides: tuple[str, ...] = ()

    override_aliases: ClassVar[dict[str, tuple[str, ...]]] = BASE_REWARD_ALIASES

    def __post_init__(self) -> None:
        if self.num_envs < 1:
            raise ValueError(f"env.num_envs={self.num_envs}: need at least one environment")
        check_model_names(self.actuator_models, f"env.actuator_models={list(self.actuator_models)}")


class SparsetravEnv(VecEnv):
    """``num_envs`` copies of ``task`` on the backend ``sim.backend`` names."""

    def __init__(self, task: Task, cfg: EnvConfig | None = None,
                 registry: Registry | None = None) -> None:
        cfg = cfg or EnvConfig()
        self.device = torch.device(cfg.sim.device)
        # Task, sensor and actuation code allocates without device=; running it in the
        # env's default-device scope puts those tensors on the backend's device.
        with device_scope(self.device):
            self._build(task, cfg, registry)

    def _build(self, task: Task, cfg: EnvConfig, registry: Registry | None) -> None:
        if cfg.curriculum is None:
            cfg = dataclasses.replace(cfg, curriculum=task.config.curriculum)
        self.env_cfg, self.task = cfg, task
        self.cfg = {"env": dataclasses.asdict(cfg), "task": dataclasses.asdict(task.config)}
        self.registry = registry or get_registry()
        self.robot = self.registry.get("robot", task.config.robot)
        self.num_envs = cfg.num_envs
        # On the env's device: draws made under the device scope must use a generator there.
        self.gen = torch.Generator(device=self.device).manual_seed(cfg.seed)
        self.np_rng = np.random.default_rng(cfg.seed)

        spec = task.build_scene(self)
        self.model = spec.compile()
        extension = load_extension(cfg.model_extension, self.registry)
        extension.apply_model(self.model, self.robot.joint_names)
        self.backend = make_backend(self.model, self.num_envs, cfg.sim)
        self.device = self.backend.device  # e.g. "cuda" resolved to the index warp chose
        joints = self.robot.joint_table()
        # The actuation models step at the physics rate, so they take their timing from
        # the sim config (a validation profile may change dt and substeps).
        base = self.robot.actuation()
        actuation = dataclasses.replace(
            base, dt=cfg.sim.dt, substeps=cfg.sim.substeps,
            models=(*base.models, *cfg.actuator_models),
            model_overrides=(*base.model_overrides, *cfg.actuator_model_overrides))
        actuation = extension.apply_actuation(actuation)
        self.pipeline = ActuationPipeline(actuation, num_envs=self.num_envs, joints=joints,
                                         device=self.device, registry=self.registry)
        self.actuated = ActuatedRobot(self.backend, self.pipeline)
        self.dt = cfg.sim.control_dt
        self.max_episode_length = round(task.config.episode_length_s / self.dt)
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long)
        self._resolve_ids()
        self.num_actions = len(self.ids.action_joints)
        names = self.pipeline.joints.names
        # (A,) [rad per unit of action], in action order.
        self.action_scale = action_scales(
            task.config.action_scale, task.config.joint_action_scale,
            [names[i] for i in self.ids.action_joints.tolist()]).to(self.device)
        self.actions = torch.zeros(self.num_envs, self.num_actions, dtype=torch.float64)
        self.targets = self.pipeline.joints.default_pos.expand(self.num_envs, -1).clone()
        # Joint targets at zero action, (J,) [rad]: the robot's default pose unless the
        # task sets another nominal pose in setup() (e.g. arms overhead for hanging).
        # Export writes it into the policy metadata, so deploy uses the same offset.
        self.action_offset = self.pipeline.joints.default_pos.clone()

        self.sensors = {}
        if task.config.lidar:
            self.sensors["lidar"] = self._build_sensor(task.config.lidar_sensor,
                                                       task.config.lidar_overrides)
        task.setup(self)
        # These three default to device="cpu" (not the scope's device): pass ours.
        self.ended_in_success = torch.zeros(self.num_envs, dtype=torch.bool)
        self.rewards = RewardManager(build_terms(cfg.rewards) + task.reward_terms(),
                                     self.num_envs, self.dt, device=self.device)
        self.curriculum = LevelCurriculum(cfg.curriculum, self.num_envs, device=self.device)
        dr = cfg.randomization
        self.disturbances = Disturbances(dr.disturbances, self.num_envs, self.ids.torso, self.gen)
        self.assist = BalanceAssist(task.config.balance_assist, self.ids.base,
                                    self.ids.foot_bodies)
        if dr.enabled:
            apply_startup(self.backend, self.pipeline, dr.startup, self.ids.robot_bodies,
                          self.ids.torso, self.gen)
        frame_dim = 3 * self.num_actions + 6
        self.history = FrameHistory(self.num_envs, frame_dim, task.config.history_length,
                                    device=self.device)
        self._prev_body_pos = torch.zeros(self.num_envs, self.model.nbody, 3, dtype=torch.float64)
        self.body_lin_vel = torch.zeros_like(self._prev_body_pos)  # (N, nbody, 3) [m/s]
        self.filter_result = self.pipeline.set_targets(self.targets)
        self.terminated = torch.zeros(self.num_envs, dtype=torch.bool)
        self._reset(torch.arange(self.num_envs))
        self._obs = self._observations()

    def _build_sensor(self, name: str, overrides: tuple[str, ...]):
        """A registered sensor on this env's backend.

        Sensor protocol: ``reset(env_ids, capture=True)`` (new episodes; cast now),
        ``update()`` (once per control step; the sensor keeps its own rate) and
        ``frame.data`` (the observation tensor).
        """
        spec = self.registry.get("sensor", name)
        config = apply_overrides(spec.default_config(), overrides)
        return spec.build(config)(self.backend, generator=self.gen)

    # -- ids ------------------------------------------------------------------------
    def _resolve_ids(self) -> None:
        layout, robot = self.backend.layout, self.robot
        names = self.pipeline.joints.names
        held = set(robot.held_joints)
        base = layout.floating_base_body()
        robot_bodies = [b for b in range(layout.nbody) if layout.body_rootid[b] == base]
        hands = [layout.body(b) for b in robot.hand_bodies]
        feet = [layout.body(b) for b in robot.foot_bodies]
        limb_joints = [(limb, torch.tensor([names.index(j) for j in joints]))
                       for limb, joints in robot.limbs.items()]
        self.ids = types.SimpleNamespace(
            base=base,
            torso=layout.body(robot.torso_body) if robot.torso_body else base,
            robot_bodies=torch.tensor(robot_bodies),
            action_joints=torch.tensor([i for i, n in enumerate(names) if n not in held]),
            contact_bodies=torch.tensor(hands + feet),
            hand_bodies=torch.tensor(hands), foot_bodies=torch.tensor(feet),
            undesired_bodies=torch.tensor([b for b in robot_bodies
                                           if b not in hands + feet and b != 0]),
            arm_joints=torch.tensor([names.index(j) for j in robot.arm_joints]),
            limb_joints=limb_joints,
        )

    @functools.cached_property
    def mirror(self) -> EnvMirror:
        """Left/right mirrors of this env's states, actions and observations (built on
        first use: symmetry augmentation, tests)."""
        return EnvMirror(self)

    # -- state views used by rewards and tasks -------------------------------------
    @property
    def base_pos(self) -> torch.Tensor:
        return self.backend.qpos[:, :3]

    @property
    def base_quat(self) -> torch.Tensor:
        return self.backend.qpos[:, 3:7]

    @property
    def body_contact_force(self) -> torch.Tensor:
        """(N, nbody) |contact force| on each body [N] (applied disturbances removed)."""
        ext = self.backend.output("cfrc_ext")[:, :, 3:6] - self.backend.xfrc_applied[:, :, :3]
        return torch.linalg.norm(ext, dim=-1)

    def term_env(self, task: Task | None = None) -> TermEnv:
        """What reward terms read now (:class:`TermEnv`; ``task``: a phase block instead
        of :attr:`task`)."""
        return TermEnv.of(self, task)

    # -- VecEnv ---------------------------------------------------------------------
    def get_observations(self) -> TensorDict:
        return self._obs

    def step(self, actions: torch.Tensor):
        with device_scope(self.device):  # resets and task hooks allocate inside a step
            return self._step(actions)

    def _step(self, actions: torch.Tensor):
        self.actions = actions.detach().to(self.device, torch.float64).clamp(-ACTION_CLIP,
                                                                             ACTION_CLIP)
        self.targets[:, self.ids.action_joints] = (
            self.action_offset[self.ids.action_joints] + self.action_scale * self.actions)
        self.task.pre_physics(self)
        if self.env_cfg.randomization.enabled:
            # Before physics, so the wrench in xfrc_applied is the one the step felt
            # (body_contact_force subtracts it from the external force).
            self.disturbances.step(self.backend, self.dt)
        self.assist.apply(self)
        self._prev_body_pos.copy_(self.backend.xpos)
        self.filter_result = self.actuated.control_step(self.targets)
        self.body_lin_vel = (self.backend.xpos - self._prev_body_pos) / self.dt
        self.episode_length_buf += 1
        self.task.post_physics(self)
        for sensor in self.sensors.values():
            sensor.update()

        failures = self.task.failures(self)
        # Non-finite states are the backends' to report (failed_envs); a NaN qvel fails the
        # comparison too.
        diverged = ~(self.backend.qvel.abs() <= self.env_cfg.sim.max_qvel).all(dim=1)
        diverged[self.backend.failed_envs().to(diverged.device)] = True
        failures = {**failures, "diverged": diverged}
        failed = torch.zeros(self.num_envs, dtype=torch.bool)
        for mask in failures.values():
            failed |= mask
        cuts = self.task.time_outs(self)
        self.terminated = failed
        time_out = self.episode_length_buf >= self.max_episode_length
        for mask in cuts.values():
            time_out = time_out | mask
        time_out &= ~failed
        # An episode that ends in a failure is no success, whatever it did before.
        success = self.task.success(self) & ~failed
        # Ended by its success: a termination for rsl-rl (no bootstrap), never a time-out.
        succeeded = (success if self.task.config.end_on_success else torch.zeros_like(success))
        self.terminated = failed | succeeded
        time_out &= ~succeeded
        done = failed | time_out | succeeded
        # What the "success" term pays: the episode ends now, as a success.
        self.ended_in_success = success & done
        # A diverged state's terms measure the solver's blow-up, not the policy: dropped.
        reward = self.rewards.compute(self.term_env(), failed, void=diverged)
        reward = torch.nan_to_num(reward, nan=0.0, posinf=0.0, neginf=0.0)

        logs = {}
        reset_ids = torch.nonzero(done).flatten()
        if len(reset_ids):
            seconds = self.episode_length_buf.double() * self.dt
            logs.update(self.rewards.pop_episode_logs(reset_ids, seconds))
            for name, mask in {**failures, **cuts}.items():
                logs[f"Episode_Termination/{name}"] = mask[reset_ids].double().mean()
            logs["Episode_Termination/time_out"] = time_out[reset_ids].double().mean()
            if self.task.config.end_on_success:
                logs["Episode_Termination/success"] = succeeded[reset_ids].double().mean()
            logs["Episode/success"] = success[reset_ids].double().mean()
            credited = self.assist.credited(reset_ids, success[reset_ids],
                                            self.curriculum.levels)
            self.curriculum.update(reset_ids, credited, failed[reset_ids])
            if self.curriculum.cfg.enabled:  # curriculum off (evaluation): no assist ever
                self.assist.update(reset_ids, failed[reset_ids], self.curriculum.levels)
            self._reset(reset_ids)
        logs["Curriculum/level_mean"] = self.curriculum.levels.mean()
        if self.assist.cfg.enabled:
            logs["Curriculum/assist_mean"] = self.assist.scale(self.curriculum.levels).mean()
        self._obs = self._observations()
        extras = {"time_outs": time_out, "log": logs}
        return self._obs, reward.float(), done, extras

    # -- resets and observations ------------------------------------------------------
    def _reset(self, env_ids: torch.Tensor) -> None:
        self.actuated.reset(env_ids)
        self.backend.xfrc_applied[env_ids] = 0.0
        if self.env_cfg.randomization.enabled:
            apply_reset_actuation(self.pipeline, self.env_cfg.randomization.reset, env_ids,
                                  self.gen)
            self.disturbances.reset(self.backend, env_ids)
        self.task.reset(self, env_ids)
        # Finite differences of the last episode's motion must not reach the new one (the
        # balance assist reads the feet's velocity before the first step).
        self.body_lin_vel[env_ids] = 0.0
        self.episode_length_buf[env_ids] = 0
        self.actions[env_ids] = 0.0
        self.targets[env_ids] = self.action_offset
        self.history.reset(env_ids, self._proprio()[env_ids])
        for sensor in self.sensors.values():
            sensor.reset(env_ids, capture=True)

    def _proprio(self) -> torch.Tensor:
        a = self.ids.action_joints
        q_rel = self.actuated.q[:, a] - self.pipeline.joints.default_pos[a]
        frame = proprio_frame(q_rel, self.actuated.qd[:, a], self.base_quat,
                              self.backend.qvel[:, 3:6], self.actions)
        return frame.float()

    def _observations(self) -> TensorDict:
        """The task's declared groups (:mod:`~sparsetrav.core.env.observations`) after
        pushing this step's proprio frame; their term layout is kept in
        :attr:`observation_layout` (group -> [(term, width)], the mirror splits by it)."""
        self.history.push(self._proprio())
        groups, self.observation_layout = evaluate_observations(
            self.task.observation_groups(), self.term_env(), self.env_cfg.critic_state)
        return TensorDict(groups, batch_size=[self.num_envs])

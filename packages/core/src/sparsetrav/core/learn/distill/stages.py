"""The three distillation stages as small subclasses of rsl-rl's algorithms.

(i) :class:`PhaseDistillation` (``Distillation``): DAgger — the student's own
    action drives the env, the active phase's teacher labels it; MSE through
    truncated BPTT (one backward per ``gradient_length`` steps), plus the
    optional centerline auxiliary loss on the GRU state.
(ii) :class:`CriticWarmup` (``RegularizedPPO`` with the surrogate off): the
    critic regresses unclipped GAE returns while the actor keeps its BC loss.
(iii) :class:`RegularizedPPO` (``PPO``): clipped surrogate + value loss +
    w_bc(k) · BC anchor, advantages standardized per phase, value loss
    weighted per phase by the clipped inverse return variance
    (:mod:`.phase_stats` has the formulas).

Teacher labels travel through rsl-rl's own ``RolloutStorage`` as an extra
observation group ``teacher_actions`` (stages ii, iii), so the recurrent
mini-batch generator pads and slices them like every other group.
"""

from __future__ import annotations

from collections.abc import Callable

import torch
import torch.nn as nn
from rsl_rl.algorithms import PPO, Distillation
from rsl_rl.utils import unpad_trajectories
from tensordict import TensorDict

from sparsetrav.core.learn.distill.distill_config import BCAnchorConfig
from sparsetrav.core.learn.distill.phase_stats import (
    per_phase_mse,
    phase_value_weights,
    standardize_per_phase,
)

TEACHER_GROUP = "teacher_actions"
AuxLoss = Callable[[torch.Tensor, torch.Tensor], torch.Tensor]


def with_teacher_group(obs: TensorDict, actions: torch.Tensor) -> TensorDict:
    """``obs`` plus group ``teacher_actions`` (N, A) (a shallow copy)."""
    out = obs.copy()
    out[TEACHER_GROUP] = actions
    return out


class _PhaseLog:
    """Accumulates per-phase BC error sums over an update."""

    def __init__(self, phase_names: tuple[str, ...]) -> None:
        self.names = phase_names
        self.sums = torch.zeros(len(phase_names), dtype=torch.float64)
        self.counts = torch.zeros(len(phase_names), dtype=torch.float64)

    def add(self, pred: torch.Tensor, target: torch.Tensor, phase: torch.Tensor) -> None:
        s, c = per_phase_mse(pred, target, phase, len(self.names))
        self.sums += s.double().cpu()
        self.counts += c.double().cpu()

    def losses(self) -> dict[str, float]:
        return {f"bc_{n}": (float(s / c) if c > 0 else float("nan"))
                for n, s, c in zip(self.names, self.sums, self.counts, strict=True)}


class PhaseDistillation(Distillation):
    """Stage i. Loss per backward window of ``gradient_length`` steps:
    Σ_t [MSE(student(o_t), a^T_{p_t}(o_t)) + aux_weight · L_centerline(t)].

    ``update`` is this class's own (it adds the per-phase log and the auxiliary loss), so
    it keeps its own GRU carry between updates (``student_carry``) instead of the parent's
    private attribute, whose name changed within rsl-rl 5.x (5.5.1 ``last_hidden_states``,
    5.5.2 ``last_student_hidden_state``). From the parent it uses only what its
    constructor documents: ``student``, ``teacher``, ``storage``, ``transition``,
    ``optimizer``, ``loss_fn``, ``num_learning_epochs``, ``gradient_length``,
    ``max_grad_norm`` and ``num_updates`` (the same in rsl-rl 5.0.0–5.5.2).
    """

    def __init__(self, student, teacher, storage, phase_names: tuple[str, ...] = ("main",),
                 aux_loss_fn: AuxLoss | None = None, aux_weight: float = 0.0,
                 aux_group: str = "aux", **kwargs) -> None:
        super().__init__(student, teacher, storage, **kwargs)
        self.phase_names = tuple(phase_names)
        self.aux_loss_fn, self.aux_weight, self.aux_group = aux_loss_fn, aux_weight, aux_group
        self.teacher_loaded = True  # the PhaseTeacher is built from trained runs
        self.student_carry = None  # GRU state at the end of the last update's rollout

    def act(self, obs: TensorDict) -> torch.Tensor:
        # DAgger: visit the student's states (its mean action), label with the teacher.
        self.transition.actions = self.student(obs).detach()
        self.transition.privileged_actions = self.teacher(obs).detach()
        self.transition.observations = obs
        return self.transition.actions

    def update(self) -> dict[str, float]:
        """Replay the rollout step by step (the GRU carries its state across steps, reset at
        dones); backward every ``gradient_length`` steps, then detach (truncated BPTT)."""
        self.num_updates += 1
        log = _PhaseLog(self.phase_names)
        total_bc = total_aux = 0.0
        count = 0
        for _ in range(self.num_learning_epochs):
            self.student.reset(hidden_state=self.student_carry)
            self.student.detach_hidden_state()
            loss = 0.0
            for batch in self.storage.generator():
                obs = batch.observations
                actions = self.student(obs)
                bc = self.loss_fn(actions, batch.privileged_actions)
                loss = loss + bc
                total_bc += bc.item()
                if self.aux_loss_fn is not None and self.aux_weight > 0:
                    aux = self.aux_loss_fn(self.student.predict_centerline(), obs[self.aux_group])
                    loss = loss + self.aux_weight * aux
                    total_aux += aux.item()
                log.add(actions, batch.privileged_actions, obs["phase"].squeeze(-1))
                count += 1
                if count % self.gradient_length == 0:
                    self.optimizer.zero_grad()
                    loss.backward()
                    if self.max_grad_norm:
                        nn.utils.clip_grad_norm_(self.student.parameters(), self.max_grad_norm)
                    self.optimizer.step()
                    self.student.detach_hidden_state()
                    loss = 0.0
                done = batch.dones.view(-1)
                self.student.reset(done)
                self.student.detach_hidden_state(done)
        self.student_carry = self.student.get_hidden_state()
        self.student.detach_hidden_state()
        self.student.update_normalization(self.storage.observations.flatten(0, 1))
        self.storage.clear()
        return {"bc": total_bc / max(count, 1), "aux": total_aux / max(count, 1),
                **log.losses()}


class RegularizedPPO(PPO):
    """Stage iii. Per mini-batch:

        L = c_s · L_clip(Â) + c_v · (1/n) Σ_i ŵ_{p_i} ℓ_V,i - c_e · H
            + w_bc(k) · MSE(μ_θ(o), a^T_p(o)) + aux_weight · L_centerline

    Â: advantages standardized per phase (``standardize_per_phase``); ŵ_p: normalized
    clipped inverse return variance of phase p (``phase_value_weights``); ℓ_V: squared
    value error (clipped as rsl-rl's when ``use_clipped_value_loss``); w_bc(k): the BC
    anchor schedule at this stage's k-th update; c_s = ``surrogate_coef`` (1 here).
    Multi-GPU, RND and symmetry are not supported (the student is recurrent).

    ``update`` replaces rsl-rl's PPO update and reads these of the parent's attributes:
    ``rnd``, ``symmetry``, ``is_multi_gpu``, ``desired_kl``, ``schedule``,
    ``learning_rate``, ``optimizer``, ``clip_param``, ``use_clipped_value_loss``,
    ``value_loss_coef``, ``entropy_coef``, ``max_grad_norm``, the storage's mini-batch
    generators and their batch fields — as in rsl-rl 5.0.1 through 5.5.2 (checked by
    reading each release's ``algorithms/ppo.py``).
    """

    surrogate_coef = 1.0

    def __init__(self, actor, critic, storage, teacher: nn.Module,
                 bc: BCAnchorConfig | None = None, phase_names: tuple[str, ...] = ("main",),
                 value_weight_clip: tuple[float, float] = (1e-3, 1e3),
                 aux_loss_fn: AuxLoss | None = None, aux_weight: float = 0.0,
                 aux_group: str = "aux", **kwargs) -> None:
        super().__init__(actor, critic, storage, **kwargs)
        self.student_module = actor  # the uncompiled student, for save (rsl-rl 5.0 has no handle)
        if self.rnd or self.symmetry or self.is_multi_gpu:
            raise ValueError("RegularizedPPO supports neither RND, symmetry nor multi-GPU")
        self.teacher = teacher
        self.bc = bc or BCAnchorConfig()
        self.phase_names = tuple(phase_names)
        self.value_weight_clip = value_weight_clip
        self.aux_loss_fn, self.aux_weight, self.aux_group = aux_loss_fn, aux_weight, aux_group
        self.value_weights = torch.ones(len(self.phase_names))
        self.num_updates = 0

    def bc_weight(self) -> float:
        return self.bc.weight(self.num_updates)

    def act(self, obs: TensorDict) -> torch.Tensor:
        # The label rides in the stored observations (see the module docstring).
        return super().act(with_teacher_group(obs, self.teacher(obs)))

    def compute_returns(self, obs: TensorDict) -> None:
        super().compute_returns(obs)
        st = self.storage
        phase = st.observations["phase"]  # (T, N, 1) like returns and values
        # Replace rsl-rl's global standardization by the per-phase one.
        st.advantages = standardize_per_phase(st.returns - st.values, phase)
        self.value_weights = phase_value_weights(st.returns, phase, len(self.phase_names),
                                                 self.value_weight_clip)

    def _adapt_learning_rate(self, old_params, new_params) -> None:
        # As rsl-rl's PPO (single process): keep the KL near desired_kl.
        if self.desired_kl is None or self.schedule != "adaptive":
            return
        with torch.inference_mode():
            kl = torch.mean(self.actor.get_kl_divergence(old_params, new_params))
        if kl > self.desired_kl * 2.0:
            self.learning_rate = max(1e-5, self.learning_rate / 1.5)
        elif 0.0 < kl < self.desired_kl / 2.0:
            self.learning_rate = min(1e-2, self.learning_rate * 1.5)
        for group in self.optimizer.param_groups:
            group["lr"] = self.learning_rate

    def update(self) -> dict[str, float]:
        recurrent = self.actor.is_recurrent or self.critic.is_recurrent
        make = (self.storage.recurrent_mini_batch_generator if recurrent
                else self.storage.mini_batch_generator)
        w_bc = self.bc_weight()
        log = _PhaseLog(self.phase_names)
        sums = dict.fromkeys(("value", "surrogate", "entropy", "bc", "aux"), 0.0)
        n = 0
        for batch in make(self.num_mini_batches, self.num_learning_epochs):
            masks = batch.masks

            def unpad(x, masks=masks):
                return x if masks is None else unpad_trajectories(x, masks)

            self.actor(batch.observations, masks=masks, hidden_state=batch.hidden_states[0],
                       stochastic_output=True)
            log_prob = self.actor.get_output_log_prob(batch.actions)
            mean, entropy = self.actor.output_mean, self.actor.output_entropy
            params = self.actor.output_distribution_params
            aux = None
            if self.aux_loss_fn is not None and self.aux_weight > 0:
                aux = self.aux_loss_fn(self.actor.predict_centerline(),
                                       unpad(batch.observations[self.aux_group]))
            values = self.critic(batch.observations, masks=masks,
                                 hidden_state=batch.hidden_states[1])
            labels = unpad(batch.observations[TEACHER_GROUP])
            phase = unpad(batch.observations["phase"]).long()  # (..., 1) like values
            self._adapt_learning_rate(batch.old_distribution_params, params)

            ratio = torch.exp(log_prob - batch.old_actions_log_prob.squeeze(-1))
            adv = batch.advantages.squeeze(-1)
            surrogate = torch.max(-adv * ratio, -adv * ratio.clamp(1.0 - self.clip_param,
                                                                   1.0 + self.clip_param)).mean()
            err = (values - batch.returns).square()
            if self.use_clipped_value_loss:
                clipped = batch.values + (values - batch.values).clamp(-self.clip_param,
                                                                       self.clip_param)
                err = torch.max(err, (clipped - batch.returns).square())
            value_loss = (self.value_weights.to(err.dtype)[phase] * err).mean()
            bc = (mean - labels).square().mean()
            loss = (self.surrogate_coef * surrogate + self.value_loss_coef * value_loss
                    - self.entropy_coef * entropy.mean() + w_bc * bc)
            if aux is not None:
                loss = loss + self.aux_weight * aux

            self.optimizer.zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(self.actor.parameters(), self.max_grad_norm)
            nn.utils.clip_grad_norm_(self.critic.parameters(), self.max_grad_norm)
            self.optimizer.step()

            log.add(mean, labels, phase.squeeze(-1))
            for key, v in (("value", value_loss), ("surrogate", surrogate),
                           ("entropy", entropy.mean()), ("bc", bc), ("aux", aux)):
                sums[key] += 0.0 if v is None else v.item()
            n += 1
        obs = self.storage.observations.flatten(0, 1)
        self.actor.update_normalization(obs)
        self.critic.update_normalization(obs)
        self.storage.clear()
        self.num_updates += 1
        out = {k: v / max(n, 1) for k, v in sums.items()}
        out["bc_weight"] = w_bc
        out.update({f"value_weight_{p}": float(w)
                    for p, w in zip(self.phase_names, self.value_weights, strict=True)})
        return {**out, **log.losses()}

    def save(self) -> dict:
        return {**super().save(), "student_state_dict": self.student_module.state_dict()}


class CriticWarmup(RegularizedPPO):
    """Stage ii: no surrogate and no entropy bonus; the critic regresses the unclipped GAE
    returns (per-phase weighted as in stage iii) while the actor keeps its BC loss at the
    constant ``bc.warmup_weight``; fixed learning rate."""

    surrogate_coef = 0.0

    def __init__(self, *args, **kwargs) -> None:
        kwargs.update(use_clipped_value_loss=False, entropy_coef=0.0, schedule="fixed")
        super().__init__(*args, **kwargs)

    def bc_weight(self) -> float:
        return self.bc.warmup_weight

"""The actuation-side effect library (registered by sparsetrav-core through ``register_effects``).

Each effect writes into the actuation pipeline's own params dataclasses (or
MuJoCo's joint friction fields), scalar over all joints. Effects with
``extra["per_joint"]`` / ``extra["per_joint_model"]`` also come as one effect per
joint (:mod:`.joint_effects`); the finder's held-out test picks scalar or per joint.
"""

from __future__ import annotations

import numpy as np

from sparsetrav.core.sysid.effect import Effect, EffectParam, replace_in


def _scale(cfg, v):
    return replace_in(cfg, "offsets", torque_scale=float(v["scale"]))


def _bias(cfg, v):
    return replace_in(cfg, "offsets", torque_bias=float(v["bias"]))


def _zero(cfg, v):
    return replace_in(cfg, "offsets", zero_offset=float(v["offset"]))


def _pd(cfg, v):
    return replace_in(cfg, "pd", kp_scale=float(v["kp_scale"]), kd_scale=float(v["kd_scale"]))


def _delay(cfg, v):
    return replace_in(cfg, "delay", steps=round(v["steps"]))


def _battery(cfg, v):
    return replace_in(cfg, "battery", k_sag_scale=float(v["k_sag_scale"]))


def _recovery(cfg, v):
    return replace_in(cfg, "battery", t_rec=cfg.battery.t_rec * float(v["t_rec_scale"]))


def _floor(cfg, v):
    return replace_in(cfg, "battery", v_min=cfg.battery.v_min + float(v["v_min_shift"]))


def _nominal(cfg, v):
    return replace_in(cfg, "battery", v_nom=cfg.battery.v_nom + float(v["v_nom_shift"]))


def _thermal(cfg, v):
    return replace_in(cfg, "thermal", derating=float(v["derating"]))


def _friction(model, v, dof_ids) -> None:
    """MuJoCo's own joint friction: ``dof_frictionloss`` (Coulomb) and ``dof_damping``."""
    ids = np.asarray(dof_ids, dtype=np.int64)
    model.dof_frictionloss[ids] += float(v["coulomb"])
    model.dof_damping[ids] += float(v["viscous"])


ACTUATION_EFFECTS: tuple[Effect, ...] = (
    Effect("battery_sag", "battery", "battery sag stronger or weaker than modelled (k_sag scale)",
           (EffectParam("k_sag_scale", 1.0, 0.1, 4.0, resolution=0.05),), apply_actuation=_battery),
    # The paper's other three battery constants. Shifts and a scale of the log's own
    # baseline values, so the neutral is the baseline whatever the log declares.
    Effect("battery_recovery", "battery",
           "voltage recovers faster or slower than modelled (T_rec scale)",
           (EffectParam("t_rec_scale", 1.0, 0.3, 5.0, resolution=0.1, fd_step=0.02),),
           apply_actuation=_recovery),
    # Whole volts, searched exhaustively: the residual is flat in V_min wherever the
    # sag target never reaches the floor (the baseline's 30 V on most logs), so a
    # finite-difference step from the neutral sees nothing.
    Effect("battery_floor", "battery", "the sag stops at another floor voltage (V_min shift)",
           (EffectParam("v_min_shift", 0, -15, 15, "V", integer=True, resolution=1),),
           apply_actuation=_floor),
    Effect("battery_nominal", "battery",
           "the unloaded voltage differs from V_nom (state of charge; V_nom shift)",
           (EffectParam("v_nom_shift", 0.0, -6.0, 6.0, "V", resolution=0.2, fd_step=0.05),),
           apply_actuation=_nominal),
    Effect("thermal_derating", "actuator",
           "hot windings deliver less torque: tau x (1 - k I) on the thermal joints",
           (EffectParam("derating", 0.0, 0.0, 0.6, resolution=0.02),), apply_actuation=_thermal),
    Effect("torque_scale", "actuator", "delivered torque scaled (torque-constant error)",
           (EffectParam("scale", 1.0, 0.5, 1.5, resolution=0.01),), apply_actuation=_scale,
           extra={"per_joint": {"scale": ("offsets", "torque_scale", "mul")}}),
    Effect("torque_bias", "actuator", "constant torque offset on every joint",
           (EffectParam("bias", 0.0, -5.0, 5.0, "N·m", resolution=0.1),), apply_actuation=_bias,
           extra={"per_joint": {"bias": ("offsets", "torque_bias", "add")}}),
    Effect("motor_zero_offset", "dynamics", "encoder zero off: the drive sees q + delta",
           # Secant steps of a resolution: the joints' own Coulomb friction (0.8 N·m on
           # the PM-01) sticks small perturbations, so a tiny step sees too little.
           (EffectParam("offset", 0.0, -0.1, 0.1, "rad", resolution=0.005, fd_step=0.005),),
           apply_actuation=_zero,
           # The true position is the measured one less the offset (dynamics windows).
           # Not per joint: one arm joint's offset took up the mass / armature misfit of
           # independent null logs (2 of 7 named, 0.013-0.04 rad).
           extra={"state_offset": "offset"}),
    Effect("joint_friction", "dynamics", "joint Coulomb + viscous friction (MuJoCo dof fields)",
           (EffectParam("coulomb", 0.0, 0.0, 10.0, "N·m", resolution=0.1, fd_step=0.1),
            EffectParam("viscous", 0.0, 0.0, 5.0, "N·m·s/rad", resolution=0.05, fd_step=0.05)),
           apply_model=_friction,
           # What it writes: the dynamics channel carries these per simulation.
           extra={"model_fields": ("dof_frictionloss", "dof_damping"), "per_joint_model": True}),
    Effect("actuation_delay", "actuator", "targets reach the drives whole control steps late",
           (EffectParam("steps", 0, 0, 6, "control steps", integer=True, resolution=1),),
           apply_actuation=_delay),
    # The part of a latency below a control step (physics substeps): the logged effort
    # (the step's first substep) shows only whole steps, ceil(latency / control_dt); the
    # substeps in which the delayed target already holds show in the dynamics windows and
    # the battery load. Replay only: the delay model counts whole control steps.
    Effect("actuation_delay_early", "dynamics",
           "the delayed targets arrive this many physics substeps before the control step "
           "(latency = steps x control_dt - early x dt)",
           (EffectParam("early", 0, 0, 3, "substeps", integer=True, resolution=1),),
           extra={"early_substeps": "early", "replay_only": True}),
    Effect("pd_gain_mismatch", "actuator", "PD stiffness and damping differ from the table",
           (EffectParam("kp_scale", 1.0, 0.5, 1.5, resolution=0.02),
            EffectParam("kd_scale", 1.0, 0.3, 2.0, resolution=0.05)),
           apply_actuation=_pd,
           extra={"per_joint": {"kp_scale": ("pd", "kp_scale", "mul"),
                                "kd_scale": ("pd", "kd_scale", "mul")}}),
)

"""``analyze_log``: read a log, build the baseline and its replay channels, find effects, summarise.

The baseline comes from the log itself: ``/sparsetrav/config`` names the robot
(``robot``), its gain profile (``gains``) and the actuation config in force
(``actuation``, the ActuationConfig as YAML); missing keys fall back to the
robot plugin's defaults. Channels that the log cannot feed are skipped with a
note (no effort → no actuator channel, no battery topic → no battery channel,
no fixed-base scene → no dynamics channel, see :mod:`.dynamics`); a log with
lidar frames and no joint topics feeds the lidar channel alone.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
import torch

from sparsetrav.core.actuation import ActuationConfig
from sparsetrav.core.config.schema import from_data
from sparsetrav.core.logs import LogFormatError, RobotLog, read_log
from sparsetrav.core.sysid.channels import ActuatorChannel, BatteryChannel, Channel
from sparsetrav.core.sysid.dynamics import DynamicsChannel, dynamics_model
from sparsetrav.core.sysid.extension import ModelExtension, replay_only
from sparsetrav.core.sysid.finder import FinderResult, find_effects, for_structure
from sparsetrav.core.sysid.joint_effects import joint_of, parent_name, per_joint_effects
from sparsetrav.core.sysid.library import load_library
from sparsetrav.core.sysid.unexplained import find_unexplained

MIN_DURATION_S = 8.0  # 4 folds of at least 2 s
# Torch intra-op threads of the replays: their tensors are small (a lidar frame set's
# 4e4 pixels, a candidate batch's joints), where a second thread only synchronises, and
# on a shared machine a descheduled worker stalls every op: the 60 s lidar log's lidar
# statistics took 0.29 s a call with 2 threads at load 4, 0.009 s with 1 (docs/sysid.md).
TORCH_THREADS = 1
RATE_TOLERANCE = 0.2


@dataclass
class Analysis:
    """Everything the report and ``summary.json`` are made of."""

    log: RobotLog
    baseline: ActuationConfig
    channels: dict[str, Channel]
    result: FinderResult
    summary: dict
    extension: ModelExtension
    notes: list[str] = field(default_factory=list)


def _check(log: RobotLog, base: ActuationConfig) -> None:
    """Units and rates: raise naming the quantity, what it looks like and what is expected."""
    if log.t.size == 0:  # a lidar-only log: its frames must span the folds
        span = float(log.lidar_t[-1] - log.lidar_t[0]) if log.lidar_t.size else 0.0
        if span < MIN_DURATION_S:
            raise LogFormatError(f"log {log.path}: {span:.1f} s of lidar frames and no joint "
                                 f"states; at least {MIN_DURATION_S:.0f} s are needed")
        return
    if log.duration < MIN_DURATION_S:
        raise LogFormatError(f"log {log.path}: {log.duration:.1f} s of joint states; at least "
                             f"{MIN_DURATION_S:.0f} s are needed (4 held-out time blocks)")
    rate = 1.0 / float(np.median(np.diff(log.t)))
    want = 1.0 / base.control_dt
    if abs(rate - want) > RATE_TOLERANCE * want:
        raise LogFormatError(f"log {log.path}: /joint_states at {rate:.1f} Hz; the robot's "
                             f"control rate is {want:.0f} Hz (record every control step)")
    if np.abs(log.q).max() > 4 * np.pi:
        raise LogFormatError(f"log {log.path}: /joint_states positions reach "
                             f"{np.abs(log.q).max():.0f}; radians are expected (degrees?)")
    if log.voltage.size:
        v = float(np.nanmedian(log.voltage))
        if not 0.3 * base.battery.v_nom <= v <= 1.5 * base.battery.v_nom:
            raise LogFormatError(f"log {log.path}: /battery voltage median {v:g}; volts near "
                                 f"V_nom = {base.battery.v_nom:g} V are expected (mV?)")


def baseline_of(log: RobotLog, registry) -> tuple[object, ActuationConfig, object]:
    """(robot spec, baseline ActuationConfig, joint table) named by the log's config."""
    robot_name = log.config.get("robot", "pm01")
    try:
        robot = registry.get("robot", robot_name)
    except Exception as err:
        raise LogFormatError(f"log {log.path}: /sparsetrav/config names robot {robot_name!r}, "
                             f"which is not registered ({err})") from None
    base = robot.actuation()
    if isinstance(log.config.get("actuation"), dict):
        base = from_data(ActuationConfig, log.config["actuation"])
    gains = log.config.get("gains", "policy")
    return robot, base, robot.joint_table(gains=gains)


def analyze_log(path, topic_map=None, registry=None, seed: int = 0,
                scene_xml: str | None = None) -> Analysis:
    """Read, check, replay and search; no files written (see :mod:`.output`).

    ``scene_xml`` replaces the log's ``/sparsetrav/scene`` for the replays that use
    the scene (dynamics, lidar).
    """
    from sparsetrav.core.plugins import get_registry

    registry = registry or get_registry()
    first = read_log(path, topic_map)
    robot, base, joints = baseline_of(first, registry)
    log = read_log(path, topic_map, expected_joints=robot.joint_names)
    _check(log, base)
    library = load_library(registry)
    library = {**library, **per_joint_effects(library, log.joint_names)}
    with torch_threads(TORCH_THREADS):
        channels, notes = build_channels(log, robot, base, joints, library, scene_xml)
        result = find_effects(channels, library, seed=seed)
    return Analysis(log=log, baseline=base, channels=channels, result=result,
                    summary=summarize(result, log), notes=notes,
                    extension=extension_of(result))


@contextmanager
def torch_threads(n: int) -> Iterator[None]:
    """Torch's intra-op thread count set to ``n`` inside, restored after."""
    old = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(old)


def extension_of(result: FinderResult) -> ModelExtension:
    """The accepted effects as a model extension; per-joint actuation values, which the
    actuation params cannot hold, go to its ``replay_only`` part."""
    apply = tuple((a.effect, a.values) for a in result.accepted if not replay_only(a.effect))
    rest = tuple((a.effect, a.values) for a in result.accepted if replay_only(a.effect))
    return ModelExtension(apply, replay_only=rest)


def build_channels(log: RobotLog, robot, base: ActuationConfig, joints, library: dict,
                   scene_xml: str | None = None) -> tuple[dict[str, Channel], list[str]]:
    """The replay channels ``log`` can feed, and a note for each one it cannot.

    The replays take the logged commands as the drives' targets: ``/joint_commands``
    holds the PD targets, already through the robot's target filter, so the filter is
    not applied again (it clipped a null log's logged targets on J18 in 365 samples).
    """
    base = dataclasses.replace(base, target_filter=dataclasses.replace(base.target_filter,
                                                                       enabled=False))
    channels: dict[str, Channel] = {}
    notes = []
    if log.has_effort:
        channels["actuator"] = ActuatorChannel(log, base, joints, library)
    else:
        notes.append("actuator channel skipped: /joint_states carries no effort")
    if log.voltage.size and log.has_effort:
        channels["battery"] = BatteryChannel(log, base, joints, library)
    else:
        notes.append("battery channel skipped: needs /battery voltage and joint effort")
    model, note = (dynamics_model(log, robot, scene_xml) if log.t.size else
                   (None, "dynamics channel skipped: the log has no joint states"))
    if model is not None:
        try:
            channels["dynamics"] = DynamicsChannel(log, base, joints, library, model)
        except LogFormatError as err:  # the other channels still tell what they can
            notes.append(f"dynamics channel skipped: {err}")
    else:
        notes.append(note)
    for chan in sorted({e.channel for e in library.values()}
                       - {"actuator", "battery", "dynamics"}):
        # Channels of other packages (lidar) come with their effects: extra["channel"].
        names = sorted(e.name for e in library.values() if e.channel == chan)
        builders = [e.extra["channel"] for e in library.values()
                    if e.channel == chan and "channel" in e.extra]
        if not builders:
            notes.append(f"{chan} channel: no replay in this version; its effects "
                         f"({', '.join(names)}) are not searched")
            continue
        channel, note = builders[0](log, library, scene_xml)
        if channel is None:
            notes.append(note)
        else:
            channels[chan] = channel
    return channels, notes


def summarize(result: FinderResult, log: RobotLog) -> dict:
    """The ``summary.json`` object (schema in docs/sysid.md)."""
    effects = [{"name": a.effect.name, "effect": parent_name(a.effect.name),
                "joint": joint_of(a.effect.name) or "all", "params": dict(a.values),
                "intervals": {k: list(v) for k, v in a.intervals.items()},
                "heldout_gain": dict(a.heldout_gain)} for a in result.accepted]
    unexplained, channels = [], {}
    for name, st in result.states.items():
        base = st.baseline_residual
        held = st.extended_residual
        channels[name] = {"baseline_rmse": float(np.sqrt(np.mean(base ** 2))),
                          "extended_rmse": float(np.sqrt(np.mean(held ** 2)))}
        row_names = getattr(st.channel, "row_names", None) or log.joint_names
        unexplained += find_unexplained(name, for_structure(st.channel, st.residual),
                                        st.channel.times, st.channel.joint, row_names)
    return {"effects": effects, "unexplained": unexplained, "channels": channels}

"""Each fault class, injected through the transport (or the policy, the operator), puts the
robot in damping in the tick the fault is detected, and the reason is logged."""

from __future__ import annotations

import logging
import math

import numpy as np
import pytest

from sparsetrav.hardware.pm01.deploy.messages import CommandMode
from sparsetrav.hardware.pm01.deploy.supervisor import FAULTS

WARMUP = 5  # healthy ticks before the fault


def _start(runtime):
    runtime.operator.put("start")
    for _ in range(WARMUP):
        rec = runtime.tick()
        runtime.clock.wait()
        assert rec.running and rec.command.mode == CommandMode.PD, runtime.supervisor.reason
    return rec


def _assert_damping(rec, runtime, fault):
    cmd = rec.command
    assert cmd.mode == CommandMode.DAMPING, f"tick {rec.tick}: {cmd.mode}"
    assert np.all(cmd.kp == 0) and np.all(cmd.kd == runtime.supervisor.config.damping_kd)
    assert np.isfinite(cmd.q_target).all()
    assert rec.trip is not None and rec.trip.fault == fault, rec.trip
    assert runtime.supervisor.reason.fault == fault


IMMEDIATE = [("nan_state", "nonfinite_observation"), ("inf_gyro", "nonfinite_observation"),
             ("huge_velocity", "observation_out_of_range"), ("joint_limit", "joint_limit"),
             ("low_battery", "low_battery"), ("robot_damping", "robot_damping"),
             ("malformed_state", "malformed_state")]


@pytest.mark.parametrize(("injected", "fault"), IMMEDIATE)
def test_state_fault_damps_in_the_same_tick_and_logs_the_reason(make_runtime, caplog,
                                                                injected, fault):
    runtime = make_runtime()
    _start(runtime)
    runtime.transport.fault = injected
    with caplog.at_level(logging.WARNING, logger="sparsetrav.hardware.pm01.deploy.supervisor"):
        rec = runtime.tick()
    _assert_damping(rec, runtime, fault)
    assert any(f"damping: {fault}" in r.getMessage() for r in caplog.records)
    runtime.clock.wait()
    runtime.transport.fault = None
    later = runtime.tick()  # latched: a healthy state does not resume the policy
    assert later.command.mode == CommandMode.DAMPING and not later.running


@pytest.mark.parametrize(("injected", "fault", "timeout_key"),
                         [("lost_communication", "lost_communication", "comm_timeout_s"),
                          ("stale_lidar", "stale_lidar", "lidar_timeout_s")])
def test_timeout_fault_damps_in_the_first_tick_past_its_timeout(make_runtime, injected, fault,
                                                                timeout_key):
    runtime = make_runtime()
    _start(runtime)
    timeout = getattr(runtime.supervisor.config, timeout_key)
    runtime.transport.fault = injected
    period = runtime.period
    # Lidar frames come every 5 ticks: the newest one at the fault may already be up to
    # 4 ticks old; communication is fresh at the fault.
    k = 0
    while k < 40:
        k += 1
        rec = runtime.tick()
        runtime.clock.wait()
        if rec.command.mode == CommandMode.DAMPING:
            break
        assert rec.running
    _assert_damping(rec, runtime, fault)
    if fault == "lost_communication":
        assert k == math.floor(timeout / period + 1e-9) + 1  # first tick with age > timeout
    else:
        age = (rec.state.stamp_ns - runtime.lidar_stamp_ns) * 1e-9
        assert timeout < age <= timeout + period + 1e-9


def test_missed_deadlines_damp_on_the_tick_that_completes_the_run(make_runtime):
    runtime = make_runtime(deadline_s=0.02, max_consecutive_misses=3)
    _start(runtime)
    runtime.transport.fault = "slow"  # every poll now takes 40 ms > the 20 ms deadline
    modes = []
    for _ in range(3):
        modes.append(runtime.tick().command.mode)
        runtime.clock.wait()
    assert modes[:2] == [CommandMode.PD, CommandMode.PD]  # one or two late ticks: survivable
    assert modes[2] == CommandMode.DAMPING
    assert runtime.supervisor.reason.fault == "missed_deadline"
    assert runtime.supervisor.missed_total >= 3


def test_nonfinite_action_damps(make_runtime):
    runtime = make_runtime()
    _start(runtime)
    step = runtime.policy.step_state

    def broken(obs, lidar, h):
        actions, h_out = step(obs, lidar, h)
        actions = actions.copy()
        actions[0, 4] = np.nan
        return actions, h_out

    runtime.policy.step_state = broken
    rec = runtime.tick()
    _assert_damping(rec, runtime, "nonfinite_action")


def test_operator_stop_damps_in_the_tick_it_arrives_and_start_resumes(make_runtime):
    runtime = make_runtime()
    _start(runtime)
    runtime.operator.put("stop")
    rec = runtime.tick()
    _assert_damping(rec, runtime, "operator_stop")
    runtime.clock.wait()
    runtime.operator.put("start")  # checks pass again: the policy runs from a fresh state
    rec = runtime.tick()
    assert rec.running and rec.command.mode == CommandMode.PD
    assert runtime.supervisor.reason is None
    frames = runtime.builder.history.frames[0]  # a fresh episode: 4 copies of the start frame
    assert all(bool((f == frames[0]).all()) for f in frames)


def test_start_is_refused_while_a_check_fails(make_runtime, caplog):
    runtime = make_runtime()
    runtime.transport.fault = "low_battery"
    runtime.operator.put("start")
    with caplog.at_level(logging.WARNING):
        for _ in range(60):  # past the 1 s start window
            rec = runtime.tick()
            runtime.clock.wait()
            assert rec.command is None and not rec.running  # nothing sent, never started
    assert any("start refused: low_battery" in r.getMessage() for r in caplog.records)


def test_every_fault_class_is_covered():
    covered = {f for _, f in IMMEDIATE} | {"lost_communication", "stale_lidar",
                                           "missed_deadline", "nonfinite_action",
                                           "operator_stop"}
    assert covered == set(FAULTS)

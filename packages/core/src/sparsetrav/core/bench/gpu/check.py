"""The GPU check's driver: runs the stages as processes within one deadline, merges their figures.

Each stage gets the smaller of its cap and the time left; at its cap it gets
SIGINT (it keeps what it wrote), then SIGTERM, then SIGKILL. ``gpu_check.json``
is rewritten after every stage: ``stages`` holds each stage's own record,
``figures`` the headline numbers and the issue's targets. The burst gets what
is left after the measurements, ending :data:`RESERVE_S` before the deadline.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

from sparsetrav.core.bench.gpu.record import write_json

RESERVE_S = 15.0  # after the burst: the last JSON and the table
MIN_STAGE_S = 20.0  # a stage is not started with less than this left
KILL_GRACE_S = 15.0  # after SIGINT, before SIGTERM
PPO_TARGET = 100_000  # env-steps/s with PPO, 4096+ envs (issue 23)


def parse(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m sparsetrav.core.bench.gpu",
                                description="GPU check: parity, throughput, a training burst")
    p.add_argument("out", type=pathlib.Path, help="folder for the JSON, log and checkpoint")
    p.add_argument("--minutes", type=float, default=8.5, help="the whole check's wall time")
    p.add_argument("--device", default="cuda:0", help="warp device (cuda:0, or cpu to rehearse)")
    p.add_argument("--task", required=True,
                   help="the parity task (one whose TaskSpec declares backend_parity)")
    p.add_argument("--checkpoint", type=pathlib.Path, required=True,
                   help="committed run folder: its config for throughput, resumed by the burst")
    p.add_argument("--sizes", default="1024,4096,8192", help="env counts for throughput")
    p.add_argument("--parity-steps", type=int, default=200)
    # 32: the ladder tasks settle their 32 terrain variants' hanging starts at build time,
    # num_envs at a time (with 2 envs, 16 rounds of 50 control steps).
    p.add_argument("--probe-envs", type=int, default=32)
    p.add_argument("--step-seconds", type=float, default=3.0, help="timed stepping per size")
    p.add_argument("--ppo-iterations", type=int, default=3, help="timed PPO iterations per size")
    p.add_argument("--burst-envs", type=int, default=4096)
    p.add_argument("--burst-max-iterations", type=int, default=None)
    p.add_argument("--burst-min-s", type=float, default=60.0,
                   help="skip the burst with less than this left")
    p.add_argument("--burst-reserve-s", type=float, default=150.0,
                   help="throughput stages stop short of leaving the burst less than this")
    p.add_argument("--task-set", action="append", default=[], metavar="KEY=VALUE",
                   help="task override for the probe, throughput and burst envs (repeatable)")
    p.add_argument("--resume-set", action="append", default=[], metavar="KEY=VALUE",
                   help="ppo.*/exploration.* override for the burst's resume (repeatable)")
    p.add_argument("--probe-s", type=float, default=180.0, help="cap: probe (cold compile)")
    p.add_argument("--parity-s", type=float, default=120.0, help="cap: parity")
    p.add_argument("--size-s", type=float, default=60.0, help="cap: throughput, per env count")
    p.add_argument("--work", type=pathlib.Path, default=pathlib.Path("build/gpu-work"),
                   help="scratch folder (burst run folder, stage files)")
    return p.parse_args(argv)


class Check:
    """The stages' shared deadline, log and JSON."""

    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        args.out.mkdir(parents=True, exist_ok=True)
        args.work.mkdir(parents=True, exist_ok=True)
        self.start = time.time()
        self.deadline = self.start + 60.0 * args.minutes - RESERVE_S
        self.log = open(args.out / "gpu_check.log", "ab", buffering=0)  # noqa: SIM115
        self.summary = {"started_utc": _utc(self.start), "deadline_utc": _utc(self.deadline),
                        "args": {k: str(v) if isinstance(v, pathlib.Path) else v
                                 for k, v in vars(args).items()},
                        "stages": {}, "figures": {}}
        self.save()

    def left(self) -> float:
        return self.deadline - time.time()

    def save(self) -> None:
        self.summary["elapsed_s"] = round(time.time() - self.start, 1)
        write_json(self.args.out / "gpu_check.json", self.summary)

    def note(self, text: str) -> None:
        line = f"[gpu-check {time.time() - self.start:6.1f}s] {text}"
        print(line, flush=True)
        self.log.write((line + "\n").encode())

    def stage(self, key: str, name: str, params: dict, cap: float) -> dict:
        """Run stage ``name`` with ``params`` for at most ``cap`` seconds (and the time left)."""
        timeout = min(cap, self.left())
        if timeout < MIN_STAGE_S:
            result = {"stage": name, "status": "skipped",
                      "why": f"{self.left():.0f} s left before the deadline"}
            return self._store(key, result)
        params_path = self.args.work / f"{key}.params.json"
        result_path = self.args.work / f"{key}.json"
        result_path.unlink(missing_ok=True)
        params_path.write_text(json.dumps(params, default=str))
        self.note(f"{key}: start (cap {timeout:.0f} s)")
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        proc = subprocess.Popen([sys.executable, "-m", "sparsetrav.core.bench.gpu.stage", name,
                                 str(params_path), str(result_path)],
                                stdout=self.log, stderr=subprocess.STDOUT, env=env)
        timed_out = _wait(proc, timeout)
        try:
            result = json.loads(result_path.read_text())
        except (OSError, ValueError):
            result = {"stage": name, "status": "no result"}
        result.update(exit_code=proc.returncode, timed_out=timed_out)
        if result.get("status") == "running":  # killed before it could say so itself
            result["status"] = "killed" if timed_out else "died"
        self.note(f"{key}: {result.get('status')} after {result.get('stage_wall_s', '?')} s"
                  + (f" ({result.get('error')})" if result.get("error") else ""))
        return self._store(key, result)

    def _store(self, key: str, result: dict) -> dict:
        stages = self.summary["stages"]
        if key.startswith("throughput_"):
            stages.setdefault("throughput", {})[key.removeprefix("throughput_")] = result
        else:
            stages[key] = result
        self.save()
        return result


def _wait(proc: subprocess.Popen, timeout: float) -> bool:
    """Wait for ``proc``; past ``timeout``: SIGINT, SIGTERM, SIGKILL. Whether it timed out."""
    try:
        proc.wait(timeout=max(timeout, 1.0))
        return False
    except subprocess.TimeoutExpired:
        pass
    for sig, grace in ((signal.SIGINT, KILL_GRACE_S), (signal.SIGTERM, 5.0)):
        proc.send_signal(sig)
        try:
            proc.wait(timeout=grace)
            return True
        except subprocess.TimeoutExpired:
            continue
    proc.kill()
    proc.wait()
    return True


def _utc(epoch: float) -> str:
    return dt.datetime.fromtimestamp(epoch, dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def _get(data: dict, *keys):
    for key in keys:
        if not isinstance(data, dict):
            return None
        data = data.get(key)
    return data


def figures(summary: dict) -> dict:
    """The headline numbers and the issue's targets, from the stages' records."""
    stages = summary["stages"]
    probe, parity, burst = (stages.get(k, {}) for k in ("probe", "parity", "burst"))
    rates = {n: {"step": _get(r, "step", "env_steps_per_s"),
                 "ppo": _get(r, "ppo", "env_steps_per_s"), "build_s": r.get("build_s"),
                 "status": r.get("status")}
             for n, r in stages.get("throughput", {}).items()}
    big_ppo = [v["ppo"] for n, v in rates.items() if int(n) >= 4096 and v["ppo"]]
    reference = _get(burst, "cpu_reference", "env_steps")
    added = burst.get("env_steps_added")
    return {
        "gpu": probe.get("gpu"), "device": summary["args"]["device"],
        "cuda_graph": probe.get("cuda_graph"),
        "first_step_s": _get(probe, "first_steps", "first_step_s"),
        "parity": {k: parity.get(k) for k in ("task", "steps_done", "window", "max_dqpos",
                                              "bound", "pass", "status")},
        "env_steps_per_s": rates,
        "burst": {k: burst.get(k) for k in ("checkpoint", "start_iteration", "last_iteration",
                                            "iterations_run", "env_steps_added",
                                            "env_steps_total", "ppo_env_steps_per_s_median",
                                            "interrupted", "status")},
        "targets": {
            "ppo_4096plus_at_least_100k": (max(big_ppo) >= PPO_TARGET) if big_ppo else None,
            "parity_within_bound": parity.get("pass"),
            "parity_steps": parity.get("steps_done"),
            "burst_env_steps_beat_3_cpu_hours": (added > reference) if added and reference
            else None,
            "cpu_3h_env_steps": reference,
        },
    }


def table(fig: dict) -> str:
    lines = [f"GPU check on {fig['gpu'] or fig['device']} (cuda_graph={fig['cuda_graph']}, "
             f"first step {fig['first_step_s']} s)"]
    par = fig["parity"]
    lines.append(f"parity {par['task']}: {par['steps_done']} steps, max |dqpos| "
                 f"{par['max_dqpos']} (bound {par['bound']}), pass={par['pass']}")
    for n, r in sorted(fig["env_steps_per_s"].items(), key=lambda kv: int(kv[0])):
        step, ppo = r["step"], r["ppo"]
        lines.append(f"{int(n):>6} envs: stepping {step or 0:>10.0f}  PPO {ppo or 0:>10.0f} "
                     f"env-steps/s  (build {r['build_s']} s, {r['status']})")
    b = fig["burst"]
    lines.append(f"burst: {b['iterations_run']} iterations, +{b['env_steps_added']} env steps "
                 f"(total {b['env_steps_total']}), checkpoint {b['checkpoint']}, {b['status']}")
    lines.append(f"targets: {json.dumps(fig['targets'])}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    check = Check(args)
    base = {"device": args.device, "checkpoint": str(args.checkpoint),
            "task_overrides": args.task_set}
    probe = check.stage("probe", "probe", {**base, "num_envs": args.probe_envs}, args.probe_s)
    graph = bool(probe.get("cuda_graph", args.device.startswith("cuda")))
    check.stage("parity", "parity", {**base, "task": args.task, "cuda_graph": graph,
                                     "steps": args.parity_steps}, args.parity_s)
    for n in sorted(int(s) for s in args.sizes.split(",") if s.strip()):
        r = check.stage(f"throughput_{n}", "throughput",
                        {**base, "cuda_graph": graph, "num_envs": n,
                         "step_seconds": args.step_seconds,
                         "ppo_iterations": args.ppo_iterations},
                        min(args.size_s, check.left() - args.burst_reserve_s))
        if r.get("timed_out"):
            break  # a larger env count takes longer still
    measured = check.summary["stages"].get("throughput", {}).get(str(args.burst_envs), {})
    if check.left() - RESERVE_S >= args.burst_min_s:
        check.stage("burst", "burst", {
            **base, "cuda_graph": graph, "num_envs": args.burst_envs, "out": str(args.out),
            "work": str(args.work), "deadline_epoch": check.deadline,
            "ppo_sps": _get(measured, "ppo", "env_steps_per_s"),
            "setup_s": float(measured.get("build_s") or 0.0) + 5.0,
            "max_iterations": args.burst_max_iterations,
            "resume_overrides": args.resume_set}, check.left() + 2 * KILL_GRACE_S)
    else:
        check._store("burst", {"stage": "burst", "status": "skipped",
                               "why": f"{check.left():.0f} s left, < {args.burst_min_s} s"})
    check.summary["figures"] = figures(check.summary)
    check.save()
    text = table(check.summary["figures"])
    check.note("done\n" + text)
    return 0

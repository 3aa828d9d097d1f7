"""Run the cases (:mod:`.cases`) through ``analyze_log`` and print one JSON line each.

``python tests/core/sysid/indepgen/sweep.py OUT_DIR [case ...] [--seeds 1,2]``: the
measured numbers of docs/sysid.md ("Independent generator") come from this.
"""

from __future__ import annotations

import json
import pathlib
import shutil
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from indepgen.cases import CASES
from indepgen.cone_lidar import ConeLidar
from indepgen.generate import Hidden, generate


def params_within(expect: dict | None, effects: list[dict]) -> list[bool]:
    """Per named effect that the case hid: its parameters within max(3 interval widths,
    15 % of the truth's departure from neutral) (the tests' rule)."""
    from sparsetrav.core.sysid.joint_effects import parent_name
    from sparsetrav.core.sysid.library import load_library

    library, out = load_library(), []
    for e in effects:
        truth = (expect or {}).get(e["name"])
        if truth is None:
            continue
        ok = True
        for p in library[parent_name(e["name"])].params:
            if p.name in truth:
                lo, hi = e["intervals"][p.name]
                tol = max(3 * (hi - lo), 0.15 * abs(truth[p.name] - p.neutral))
                ok &= abs(e["params"][p.name] - truth[p.name]) <= tol + 1e-9
        out.append(bool(ok))
    return out


def run(out: pathlib.Path, name: str, seed: int) -> dict:
    from sparsetrav.core.sysid.analyze import analyze_log

    case = CASES[name]
    path = out / f"{name}_{seed}"
    shutil.rmtree(path, ignore_errors=True)
    generate(path, Hidden(**case.hidden), seed=seed, duration_s=8.5 if case.lidar else 10.0,
             lidar=ConeLidar() if case.lidar else None)
    start = time.time()
    a = analyze_log(path)
    named = [e["name"] for e in a.summary["effects"]]
    expect = case.expect
    first_ok = (named == [] if expect == {} else
                (not [n for n in named if n.split("@")[0] in (
                    "torque_scale", "torque_bias", "pd_gain_mismatch", "actuation_delay",
                    "thermal_derating")]
                 if expect is None else bool(named) and named[0] in expect))
    return {"case": name, "seed": seed, "named": named, "first_right": first_ok,
            "params_within": params_within(expect, a.summary["effects"]),
            "params": [e["params"] for e in a.summary["effects"]],
            "withdrawn": [w.effect.name for w in a.result.withdrawn],
            "flagged": [(u["channel"], u["where"]["joints"]) for u in a.summary["unexplained"]],
            "seconds": round(time.time() - start, 1)}


def main(argv: list[str]) -> None:
    out = pathlib.Path(argv[0])
    out.mkdir(parents=True, exist_ok=True)
    seeds = [1]
    names = []
    for a in argv[1:]:
        if a.startswith("--seeds="):
            seeds = [int(s) for s in a.split("=")[1].split(",")]
        else:
            names.append(a)
    for name in names or list(CASES):
        for seed in seeds:
            print(json.dumps(run(out, name, seed)), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])

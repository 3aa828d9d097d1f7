"""The "unexplained" flag's thresholds from the null distribution of the baseline's own misfit.

On a log where nothing is hidden the baseline replay still misfits: the battery
replay's within-step torque estimate, the PD's ringing between samples, the
truth's mass errors. Its structure ratio (residual RMS / noise floor,
:mod:`.unexplained`) sits above the fixed ratio 2 on some rows of every null log
(ankles, shoulders, the battery), so a flag said nothing. This module measures
the ratio per channel and row on ``sysid synth`` null logs and writes, per row,
the threshold ``exp(mean + z sd)`` of the log ratio over the logs (a log-normal
fit: 20 logs cannot give a 0.1 % quantile directly), z for a ``FALSE_FLAG``
chance over all rows together (Bonferroni): a clean log flags nothing in
1 - FALSE_FLAG of cases. ``python -m sparsetrav.core.sysid.null_calibration
--logs 20`` rewrites ``null_ratios.json`` next to this module.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import tempfile

import numpy as np
from scipy.stats import norm

FALSE_FLAG = 0.05
TABLE = pathlib.Path(__file__).with_name("null_ratios.json")


def ratios_of(path, registry=None) -> dict[str, dict[str, float]]:
    """Structure ratio per channel and row of the baseline replay of log ``path``."""
    from sparsetrav.core.logs import read_log
    from sparsetrav.core.plugins import get_registry
    from sparsetrav.core.sysid.analyze import baseline_of, build_channels
    from sparsetrav.core.sysid.finder import for_structure
    from sparsetrav.core.sysid.library import load_library
    from sparsetrav.core.sysid.unexplained import ratio

    registry = registry or get_registry()
    robot, base, joints = baseline_of(read_log(path), registry)
    log = read_log(path, expected_joints=robot.joint_names)
    channels, _ = build_channels(log, robot, base, joints, load_library(registry))
    out: dict[str, dict[str, float]] = {}
    for name, ch in channels.items():
        res = for_structure(ch, ch.residuals([{}])[0])
        rows = getattr(ch, "row_names", None) or log.joint_names
        out[name] = {(rows[j] if j >= 0 else name): ratio(res[ch.joint == j])
                     for j in np.unique(ch.joint)}
    return out


def thresholds(samples: list[dict[str, dict[str, float]]]) -> dict[str, dict[str, float]]:
    """Per channel and row ``exp(mean + z sd)`` of log ratios (see the module docstring)."""
    rows = [(c, r) for c, per in samples[0].items() for r in per]
    z = float(norm.ppf(1.0 - FALSE_FLAG / len(rows)))
    out: dict[str, dict[str, float]] = {}
    for c, r in rows:
        x = np.log([s[c][r] for s in samples if c in s and r in s[c]])
        out.setdefault(c, {})[r] = round(float(np.exp(x.mean() + z * x.std(ddof=1))), 3)
    return out


def main(argv=None) -> None:
    from sparsetrav.core.sysid.synth import SynthConfig, synthesize

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--logs", type=int, default=20)
    ap.add_argument("--first-seed", type=int, default=500)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--out", type=pathlib.Path, default=TABLE)
    args = ap.parse_args(argv)
    samples = []
    with tempfile.TemporaryDirectory() as tmp:
        for s in range(args.first_seed, args.first_seed + args.logs):
            path = pathlib.Path(tmp) / f"null_{s}"
            synthesize(path, {}, seed=s, cfg=SynthConfig(duration_s=args.duration))
            samples.append(ratios_of(path))
            worst = max((v, c, r) for c, per in samples[-1].items() for r, v in per.items())
            print(f"seed {s}: largest ratio {worst[0]:.2f} ({worst[1]} {worst[2]})", flush=True)
    table = {"false_flag": FALSE_FLAG, "logs": args.logs, "duration_s": args.duration,
             "first_seed": args.first_seed, "thresholds": thresholds(samples)}
    args.out.write_text(json.dumps(table, indent=1, sort_keys=True) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

"""Confusion matrix of :mod:`.sweep`'s JSON lines: hidden case (rows) vs first name (columns).

``python tests/core/sysid/indepgen/matrix.py RESULTS.jsonl [...]`` prints the
Markdown table of docs/sysid.md ("Independent generator") and the figures of
issue 22's targets: right cause first, parameters within the rule, clean logs
(no name and no flag), out-of-library logs flagged and not misnamed.
"""

from __future__ import annotations

import json
import pathlib
import sys


def main(paths: list[str]) -> None:
    rows = [json.loads(line) for p in paths for line in pathlib.Path(p).read_text().splitlines()
            if line.strip()]
    cases = list(dict.fromkeys(r["case"] for r in rows))
    firsts = sorted({r["named"][0] if r["named"] else "none" for r in rows},
                    key=lambda n: (n == "none", n))
    print("| hidden \\ first name | " + " | ".join(f"`{n}`" for n in firsts) + " | seconds |")
    print("|---" * (len(firsts) + 2) + "|")
    for case in cases:
        mine = [r for r in rows if r["case"] == case]
        counts = [sum((r["named"][0] if r["named"] else "none") == n for r in mine)
                  for n in firsts]
        secs = "-".join(f"{x:.0f}" for x in sorted({min(r["seconds"] for r in mine),
                                                     max(r["seconds"] for r in mine)}))
        print(f"| {case} | " + " | ".join(str(c) if c else "" for c in counts) + f" | {secs} |")
    effect = [r for r in rows if r["case"] not in ("null", "lidar_null", "backlash")]
    nulls = [r for r in rows if r["case"] in ("null", "lidar_null")]
    within = [ok for r in effect for ok in r.get("params_within", [])]
    print()
    print(f"right cause first: {sum(r['first_right'] for r in effect)} / {len(effect)} "
          "effect logs")
    print(f"parameters within the rule: {sum(within)} / {len(within)} named hidden effects")
    print(f"clean logs: {sum(not r['named'] for r in nulls)} / {len(nulls)} no name, "
          f"{sum(not r['named'] and not r['flagged'] for r in nulls)} / {len(nulls)} "
          "no name and no flag")
    out = [r for r in rows if r["case"] == "backlash"]
    print(f"out of library (backlash): {sum(r['first_right'] and bool(r['flagged']) for r in out)}"
          f" / {len(out)} flagged and not misnamed")
    extra = [r for r in effect if r["flagged"]]
    print(f"effect logs with a flag left: {len(extra)} / {len(effect)} "
          f"({', '.join(sorted({r['case'] for r in extra}))})")


if __name__ == "__main__":
    main(sys.argv[1:])

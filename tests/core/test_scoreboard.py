"""The scoreboard tables are generated from levels.json: every cell reads back as the JSON's
numbers, only the marked blocks change, and the committed READMEs are current."""

from __future__ import annotations

import json
import pathlib
import re

import pytest

from sparsetrav.core.evaluate.binomial import clopper_pearson
from sparsetrav.core.evaluate.scoreboard import load_results, update_file

REPO = pathlib.Path(__file__).parents[2]


def _row(level, profile, k, n, **terminations):
    return {"level": level, "profile": profile, "episodes": n, "successes": k, "rate": k / n,
            "ci95": list(clopper_pearson(k, n)), "env_successes": k,
            "terminations": {"fell": 0, "time_out": n, **terminations}}


@pytest.fixture
def root(tmp_path):
    for task, rows in {
        "jump_up": [_row(0.0, "training", 17, 128), _row(1.0, "training", 0, 128),
                    _row(1.0, "validation", 1, 128)],
        "ducking": [_row(0.0, "training", 96, 128), _row(1.0, "training", 3, 128, fell=50)],
    }.items():
        (tmp_path / task).mkdir()
        (tmp_path / task / "levels.json").write_text(json.dumps(
            {"task": task, "checkpoint": f"checkpoints/{task}/model_1.pt", "levels": rows,
             "success": f"{task} rule"}))
    return tmp_path


CELL = re.compile(r"([\d.]+) \[([\d.]+), ([\d.]+)\] \((\d+)/(\d+)\)")


def test_every_summary_cell_is_the_json(root, tmp_path):
    doc = tmp_path / "README.md"
    doc.write_text("intro\n<!-- levels:begin -->\nold\n<!-- levels:end -->\noutro\n")
    assert update_file(doc, load_results(root))
    text = doc.read_text()
    assert text.startswith("intro\n<!-- levels:begin -->\n") and text.endswith(
        "<!-- levels:end -->\noutro\n")
    lines = [ln for ln in text.splitlines() if ln.startswith("| ")]
    header = [c.strip() for c in lines[0].strip("|").split("|")]
    assert header == ["task", "checkpoint", "level 0", "level 1", "level 1 (validation)"]
    by_task = {json.loads(p.read_text())["task"]: json.loads(p.read_text())
               for p in root.glob("*/levels.json")}
    seen = 0
    for line in lines[1:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows = by_task[cells[0]]["levels"]
        for label, value in zip(header[2:], cells[2:], strict=True):
            match = [r for r in rows if f"level {r['level']:g}" + (
                "" if r["profile"] == "training" else f" ({r['profile']})") == label]
            if not match:
                assert value == "–"
                continue
            r = match[0]
            rate, lo, hi, k, n = CELL.fullmatch(value).groups()
            assert (int(k), int(n)) == (r["successes"], r["episodes"])
            assert float(rate) == pytest.approx(100 * r["rate"], abs=0.05)
            assert float(lo) == pytest.approx(100 * r["ci95"][0], abs=0.05)
            assert float(hi) == pytest.approx(100 * r["ci95"][1], abs=0.05)
            seen += 1
    assert seen == 5
    assert not update_file(doc, load_results(root))  # regenerating again changes nothing


def test_detail_block_lists_the_terminations(root, tmp_path):
    doc = tmp_path / "c.md"
    doc.write_text("<!-- levels-detail:begin -->\n<!-- levels-detail:end -->\n")
    update_file(doc, load_results(root))
    assert "| ducking | 1 | 3 / 128 | 2.3 |" in doc.read_text()
    assert "fell 50, time_out 128" in doc.read_text()


def test_a_file_without_a_block_is_refused(root, tmp_path):
    doc = tmp_path / "plain.md"
    doc.write_text("no markers\n")
    with pytest.raises(ValueError, match="no scoreboard block"):
        update_file(doc, load_results(root))


@pytest.mark.parametrize("doc", ["README.md", "checkpoints/README.md"])
def test_committed_tables_equal_the_committed_json(doc):
    results = load_results(REPO / "checkpoints")
    assert not update_file(REPO / doc, results, write=False), (
        f"{doc} is stale: run `sparsetrav scoreboard README.md checkpoints/README.md`")

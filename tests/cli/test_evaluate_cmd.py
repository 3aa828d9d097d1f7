"""``sparsetrav evaluate``: a tiny end-to-end run of the zero baseline writes the report."""

import json

from click.testing import CliRunner

from sparsetrav.cli.evaluate_cmd import evaluate

TINY = ["--part", "traverse", "--part", "ducking",
        "--set", "traverse.heights=[1.75]", "--set", "traverse.episode_s=0.5",
        "--set", "ducking.diameters=[0.02]", "--set", "ducking.clearances=[1.0,1.3]",
        "--set", "ducking.episode_s=0.5", "--set", "terrain_variants=1",
        "--set", "profile.nthread=2"]


def test_zero_policy_end_to_end_writes_json_markdown_and_png(tmp_path):
    out = tmp_path / "eval"
    result = CliRunner().invoke(evaluate, ["zero", "--suite", "sim2sim", "--trials", "2",
                                           "--out", str(out), "--no-video", *TINY])
    assert result.exit_code == 0, result.output
    data = json.loads((out / "sim2sim.json").read_text())
    assert data["suite"] == "sim2sim" and data["policy"] == "zero"
    (row,) = data["traverse"]
    assert (row["h"], row["s"], row["trials"]) == (1.75, 0.35, 2)
    assert len(row["per_trial"]) == 2
    # Holding the nominal hang pose from a standing start never gets onto the bar.
    assert row["up"] == 0.0 and row["full"] == 0.0 and row["brach"] is None
    cells = {c["clearance"]: c for c in data["ducking"]}
    assert cells[1.0]["applicable"] is False and cells[1.0]["success"] is None
    assert cells[1.3]["applicable"] is True and len(cells[1.3]["per_trial"]) == 2

    md = (out / "sim2sim.md").read_text().splitlines()
    header = next(i for i, line in enumerate(md) if line.startswith("| Configuration"))
    assert md[header] == "| Configuration | h [m] | s [m] | Up | Brach. | Down | Full |"
    assert md[header + 2].startswith("| *Sim-to-sim, MuJoCo (2 trials each)*")
    cols = [c.strip() for c in md[header + 3].strip("|").split("|")]
    assert cols == ["", "1.75", "0.35", "0", "–", "–", "0"]
    assert any("| 0.020 | n/a |" in line for line in md)
    for png in ("traverse_success.png", "ducking_success.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (out / "videos").exists()


def test_unknown_policy_and_bad_override_fail_cleanly(tmp_path):
    runner = CliRunner()
    result = runner.invoke(evaluate, [str(tmp_path / "missing")])
    assert result.exit_code != 0 and "neither a baseline" in result.output
    result = runner.invoke(evaluate, ["zero", "--set", "trials=0", "--out", str(tmp_path)])
    assert result.exit_code != 0 and "trials" in result.output
    result = runner.invoke(evaluate, ["zero", "--set", "traverse.height=[1.7]", "--out",
                                      str(tmp_path)])
    assert result.exit_code != 0 and "traverse.heights" in result.output
    result = runner.invoke(evaluate, ["zero", "--part", "ladder", "--out", str(tmp_path)])
    assert result.exit_code != 0 and "unknown ['ladder']" in result.output

"""Distill one student per encoder variant from the same teachers and data budget; tabulate.

Outputs (in ``out``): ``ablation.json`` (every number, the configs and run
folders), ``ablation.md`` (the paper's table layout, values x 10^-2) and
``ablation.png`` (BC loss per phase and centerline probe per variant).
"""

from __future__ import annotations

import dataclasses
import json
import pathlib
from dataclasses import dataclass

from sparsetrav.core.learn.ablation.probe import centerline_scores, collect_probe_data
from sparsetrav.core.learn.distill.distill_config import DistillConfig
from sparsetrav.core.learn.distill.runner import distill


@dataclass(frozen=True)
class EncoderVariant:
    label: str
    encoder: str
    aux_centerline: bool


#: The rows of the paper's table, in its order.
ENCODER_VARIANTS = (
    EncoderVariant("AME-2 (PC) + aux", "ame2", True),
    EncoderVariant("AME-2 (PC)", "ame2", False),
    EncoderVariant("CNN", "cnn", False),
    EncoderVariant("MLP", "mlp", False),
    EncoderVariant("Blind", "blind", False),
)


def _encoder_params(student) -> int:
    encoder = student.fusion.encoder
    return sum(p.numel() for p in encoder.parameters())


def evaluate_variant(run, variant: EncoderVariant, eval_steps: int, eval_seed: int) -> dict:
    data = collect_probe_data(run, eval_steps, eval_seed)
    cl = centerline_scores(data, run.cfg.aux_loss)
    last = run.rows[-1] if run.rows else {}
    return {
        "label": variant.label, "encoder": variant.encoder,
        "aux_centerline": variant.aux_centerline,
        "encoder_params": _encoder_params(run.student),
        "bc": data.bc_loss(),
        "centerline_probe": cl.get("probe"),
        # The trained head's loss means something only where it was trained (the aux row).
        "centerline_head": cl.get("head") if variant.aux_centerline else None,
        "train_bc_last": {k[3:] if k.startswith("bc_") else k: v for k, v in last.items()
                          if k.startswith("bc")},
        "run_dir": str(run.run_dir),
    }


def ablate_encoders(base: DistillConfig, runs_root: pathlib.Path, out: pathlib.Path,
                    eval_steps: int = 200, eval_seed: int = 12345,
                    variants=ENCODER_VARIANTS, progress: bool = True) -> dict:
    """Stage i for each variant (stages ii/iii off), then the held-out evaluation."""
    if base.distill_iterations < 1:
        raise ValueError("distill_iterations must be >= 1: the ablation compares students "
                         "after stage i")
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for variant in variants:
        cfg = dataclasses.replace(base, encoder=variant.encoder,
                                  aux_centerline=variant.aux_centerline,
                                  warmup_iterations=0, ppo_iterations=0)
        summary = distill(cfg, runs_root, progress=progress,
                          on_finish=lambda run, v=variant: {
                              "row": evaluate_variant(run, v, eval_steps, eval_seed)})
        rows.append(summary["row"])
    budget = base.distill_iterations * base.num_envs * base.num_steps_per_env
    result = {"task": base.task, "teachers": dict(base.teachers), "seed": base.seed,
              "env_steps_per_student": budget, "eval_steps": eval_steps,
              "eval_seed": eval_seed, "variants": rows}
    (out / "ablation.json").write_text(json.dumps(result, indent=1))
    (out / "ablation.md").write_text(markdown_table(result))
    from sparsetrav.core.learn.ablation.plots import plot_ablation

    plot_ablation(result, out / "ablation.png")
    return result


def _cell(value: float | None, best: bool = False) -> str:
    if value is None or value != value:  # None or NaN
        return "–"
    text = f"{100 * value:.2f}"
    return f"**{text}**" if best else text


def _params(n: int) -> str:
    if n == 0:
        return "–"
    return f"{n / 1e6:.2f}M" if n >= 1e6 else f"{n / 1e3:.1f}k"


def markdown_table(result: dict) -> str:
    """The paper's table: Encoder | Params | BC loss (total, per phase) | CL, x 10^-2."""
    rows = result["variants"]
    phases = [k for k in rows[0]["bc"] if k != "total"]
    cols = ["total", *phases]
    best = {c: min((r["bc"][c] for r in rows if r["bc"][c] == r["bc"][c]), default=None)
            for c in cols}
    probes = [r["centerline_probe"] for r in rows if r["centerline_probe"] is not None]
    best_cl = min(probes) if probes else None
    head = ("| Encoder | Params | " + " | ".join(f"BC {c}" for c in cols)
            + " | CL probe | CL head |")
    lines = [
        f"Encoder ablation on `{result['task']}`: stage i only, "
        f"{result['env_steps_per_student']:,} env steps per student, seed {result['seed']}; "
        f"held-out rollouts of {result['eval_steps']} steps (seed {result['eval_seed']}). "
        "All values x 10^-2, lower is better; CL probe = linear decoder fit post hoc on the "
        "GRU states (held-out envs), CL head = the aux head trained with the loss.",
        "", head, "|" + "---|" * (len(cols) + 4)]
    for r in rows:
        cells = [_cell(r["bc"][c], r["bc"][c] == best[c]) for c in cols]
        lines.append(f"| {r['label']} | {_params(r['encoder_params'])} | " + " | ".join(cells)
                     + f" | {_cell(r['centerline_probe'], r['centerline_probe'] == best_cl)}"
                     + f" | {_cell(r['centerline_head'])} |")
    return "\n".join(lines) + "\n"

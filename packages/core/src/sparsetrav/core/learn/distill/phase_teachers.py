"""The privileged teachers of a multi-phase task, as one label source for distillation.

:func:`load_teacher` rebuilds a teacher run folder (``sparsetrav train``:
``config.yaml`` + the latest ``model_<it>.pt``) as an inference rsl-rl
``MLPModel`` on the student env's observations; :class:`PhaseTeacher` asks,
per env and step, the teacher of that env's current phase (``obs["phase"]``).

Matching a student task to its phase teachers is the task's declaration
(``TaskSpec.student``, a :class:`~sparsetrav.core.plugins.StudentRecipe`): the teacher
task of each phase and, where the student's observations mean something else than a
teacher was trained on, the adapter that rebuilds that teacher's input.

Teachers' actions are labels in the *student's* action space: a teacher whose
run recorded another zero-action pose (``action_space.json``; jump-up stands,
the hanging tasks tuck the legs) has its actions mapped to the same joint
targets in the student's offset and scale (:class:`ActionSpace`).
"""

from __future__ import annotations

import pathlib
from collections.abc import Callable, Mapping, Sequence

import torch
import torch.nn as nn
from rsl_rl.utils import resolve_callable
from tensordict import TensorDict

from sparsetrav.core.checkpoints import load_checkpoint
from sparsetrav.core.config import load_yaml
from sparsetrav.core.learn.action_space import ActionSpace
from sparsetrav.core.learn.teacher import latest_checkpoint
from sparsetrav.core.learn.train_config import TrainConfig
from sparsetrav.core.plugins import ObsAdapter, Registry, StudentRecipe, get_registry


class TeacherMismatchError(ValueError):
    """A teacher run that cannot drive the student env (names the phase and the widths)."""


def student_recipe(task: str, registry: Registry | None = None) -> StudentRecipe | None:
    """The registered task's distillation recipe (``TaskSpec.student``), or None."""
    return (registry or get_registry()).get("task", task).student


def _widths(obs: TensorDict, groups: Sequence[str]) -> str:
    return " + ".join(f"{g} {obs[g].shape[-1]}" for g in groups)


def load_teacher(run_dir: str | pathlib.Path, obs: TensorDict, num_actions: int, phase: str,
                 adapter: ObsAdapter | None = None, expect_task: str | None = None) -> nn.Module:
    """Teacher of ``phase`` from its run folder, checked against the env's ``obs``.

    Raises :class:`TeacherMismatchError` (or FileNotFoundError) naming the phase when the
    folder is not a teacher run, was trained on another task, or expects an observation
    or action width other than the env gives.
    """
    run_dir = pathlib.Path(run_dir)
    cfg_path = run_dir / "config.yaml"
    if not cfg_path.is_file():
        raise FileNotFoundError(f"teacher for phase {phase!r}: {run_dir} has no config.yaml "
                                "(not a `sparsetrav train` run folder)")
    cfg = load_yaml(TrainConfig, cfg_path)
    if expect_task is not None and cfg.task != expect_task:
        raise TeacherMismatchError(f"teacher for phase {phase!r}: {run_dir} was trained on "
                                   f"task {cfg.task!r}, expected {expect_task!r}")
    checkpoint = latest_checkpoint(run_dir)
    if checkpoint is None:
        raise FileNotFoundError(f"teacher for phase {phase!r}: no model_<it>.pt in {run_dir}")
    rl = cfg.rsl_rl()
    actor_cfg = dict(rl["actor"])
    model_class = resolve_callable(actor_cfg.pop("class_name"))
    groups = list(rl["obs_groups"]["actor"])
    x = adapter(obs) if adapter is not None else obs
    missing = [g for g in groups if g not in x]
    if missing:
        raise TeacherMismatchError(f"teacher for phase {phase!r} reads groups {groups}; the "
                                   f"env has no {missing}")
    state = load_checkpoint(checkpoint, keys=("actor_state_dict",),
                            kind=f"teacher checkpoint of phase {phase!r}")["actor_state_dict"]
    want_in, want_out = int(state["mlp.0.weight"].shape[1]), num_actions
    got_in = sum(int(x[g].shape[-1]) for g in groups)
    if got_in != want_in:
        raise TeacherMismatchError(
            f"teacher for phase {phase!r} ({run_dir}, task {cfg.task!r}) expects an observation "
            f"of width {want_in} ({' + '.join(groups)}); the env gives {got_in} "
            f"({_widths(x, groups)})")
    model = model_class(x, {"teacher": groups}, "teacher", want_out, **actor_cfg)
    try:
        model.load_state_dict(state)
    except RuntimeError as exc:
        raise TeacherMismatchError(f"teacher for phase {phase!r} ({checkpoint}) does not fit "
                                   f"{want_out} actions / widths {_widths(x, groups)}: "
                                   f"{exc}") from exc
    return model.eval().requires_grad_(False)


class PhaseTeacher(nn.Module):
    """``obs (N, ...) -> (N, A)``: row i is the action of ``teachers[phase_i]``.

    ``obs["phase"]`` is ``(N, 1)`` float phase ids. ``adapters[p]`` (optional) builds
    teacher p's input from the rows of its phase. Behaves like a non-recurrent rsl-rl
    model for ``Distillation`` (``reset``, ``get_hidden_state``, ...).
    """

    is_recurrent = False

    def __init__(self, teachers: Sequence[nn.Module], num_actions: int,
                 adapters: Sequence[ObsAdapter | None] | None = None,
                 phase_names: Sequence[str] | None = None,
                 action_maps: Sequence[Callable[[torch.Tensor], torch.Tensor] | None]
                 | None = None) -> None:
        super().__init__()
        self.teachers = nn.ModuleList(teachers)
        self.num_actions = num_actions
        self.adapters = list(adapters) if adapters is not None else [None] * len(teachers)
        self.phase_names = tuple(phase_names or (str(i) for i in range(len(teachers))))
        # Teacher p's actions -> the student's action space (None: the same space).
        self.action_maps = list(action_maps) if action_maps is not None else [None] * len(
            teachers)

    @torch.no_grad()
    def forward(self, obs: TensorDict, *args, **kwargs) -> torch.Tensor:
        phase = obs["phase"].reshape(-1).long()
        if phase.numel() and (phase.min() < 0 or phase.max() >= len(self.teachers)):
            raise ValueError(f"phase ids {torch.unique(phase).tolist()}: teachers exist for "
                             f"0..{len(self.teachers) - 1} ({', '.join(self.phase_names)})")
        out = torch.zeros(phase.shape[0], self.num_actions, device=phase.device)
        for p, (teacher, adapter, to_student) in enumerate(
                zip(self.teachers, self.adapters, self.action_maps, strict=True)):
            rows = torch.nonzero(phase == p).flatten()
            if len(rows):
                x = obs[rows]
                action = teacher(adapter(x) if adapter is not None else x).to(out.dtype)
                out[rows] = to_student(action) if to_student is not None else action
        return out

    # rsl-rl model interface (the teachers are feed-forward)
    def reset(self, dones: torch.Tensor | None = None, hidden_state=None) -> None:
        pass

    def get_hidden_state(self):
        return None

    def detach_hidden_state(self, dones: torch.Tensor | None = None) -> None:
        pass


def load_phase_teacher(teachers: Mapping[str, str | pathlib.Path], task: str,
                       phases: Sequence[str], obs: TensorDict, num_actions: int,
                       student_space: ActionSpace | None = None,
                       recipe: StudentRecipe | None = None) -> PhaseTeacher:
    """One teacher per phase of ``task``, in phase-id order.

    ``recipe``: the student task's :class:`StudentRecipe` (default: the registered
    task's); each phase's run must have been trained on its teacher task (without a
    recipe: the phase's name, or the task's for a single-phase task).

    ``student_space``: the student env's action space; teachers that recorded a
    different one get an action map into it (runs without ``action_space.json``
    are taken to share the student's).

    For a single-phase task the teacher may be given under the task's name (``ducking``).
    Missing or unknown phase names raise ValueError listing what ``--teacher`` expects.
    """
    names = list(phases)
    given = dict(teachers)
    if len(names) == 1 and task in given and names[0] not in given:
        given[names[0]] = given.pop(task)
    want = names if len(names) > 1 else [task]
    missing = [p for p in names if p not in given]
    unknown = [p for p in given if p not in names]
    if missing or unknown:
        detail = (f"missing {missing}" if missing else "") + (
            f"{'; ' if missing else ''}unknown {unknown}" if unknown else "")
        raise ValueError(f"task {task!r} needs one teacher per phase: "
                         f"{' '.join(f'--teacher {p}=RUN' for p in want)} ({detail})")
    if recipe is None:
        recipe = student_recipe(task)
    if recipe is not None and list(recipe.teachers) != names:
        raise ValueError(f"task {task!r} declares teachers for phases {list(recipe.teachers)} "
                         f"(StudentRecipe.teachers) but has phases {names}: declare one per "
                         "phase, in phase order")
    inputs = {} if recipe is None else recipe.teacher_inputs
    models, adapters, maps = [], [], []
    for p in names:
        adapter = inputs.get(p)
        expect = (recipe.teachers[p] if recipe is not None
                  else p if len(names) > 1 else task)
        models.append(load_teacher(given[p], obs, num_actions, p, adapter, expect_task=expect))
        adapters.append(adapter)
        space = ActionSpace.load(pathlib.Path(given[p]))
        if student_space is None or space is None or space == student_space:
            maps.append(None)
        else:
            maps.append(lambda a, src=space: src.to(student_space, a))
    return PhaseTeacher(models, num_actions, adapters, names, maps)

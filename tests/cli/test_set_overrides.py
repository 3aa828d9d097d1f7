"""`--set env.sim.nthread=1` means the same in train, distill, evaluate, env rollout and
render; an unknown key is one line naming it, its section and that section's keys."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from sparsetrav.cli.main import cli
from sparsetrav.core.config import apply_overrides
from sparsetrav.core.env.vec_env import EnvConfig


class Captured(Exception):
    """Raised by a stand-in for the command's work, carrying the argument it was given."""

    def __init__(self, value) -> None:
        super().__init__("captured")
        self.value = value


def _stand_in(index: int):
    def capture(*args, **_kwargs):
        raise Captured(args[index])
    return capture


def _run_config_nthread(cfg) -> int:
    return apply_overrides(EnvConfig(), cfg.env_overrides).sim.nthread


def _make_env_nthread(overrides) -> int:
    env = [o.removeprefix("env.") for o in overrides if o.startswith("env.")]
    return apply_overrides(EnvConfig(), env).sim.nthread


# command: (arguments, the function its work starts in, which argument holds the
# config, how to read the simulator's thread count from it)
COMMANDS = {
    "train": (["train", "jump_down"], "sparsetrav.core.learn.teacher.train_teacher", 0,
              _run_config_nthread),
    "distill": (["distill", "--task", "ducking", "--teacher", "ducking=RUN"],
                "sparsetrav.core.learn.distill.runner.distill", 0, _run_config_nthread),
    "evaluate": (["evaluate", "zero"], "sparsetrav.core.evaluate.run_sim2sim", 1,
                 _run_config_nthread),
    "env rollout": (["env", "rollout", "jump_down"], "sparsetrav.core.env.factory.make_env", 2,
                    _make_env_nthread),
    "render": (["render"], "sparsetrav.core.scene_hold.hold_scene", 0,
               lambda cfg: cfg.sim.nthread),
}


def _out(name: str, tmp_path) -> list[str]:
    return [] if name == "train" else ["--out", str(tmp_path)]


@pytest.mark.parametrize("name", list(COMMANDS))
def test_env_sim_nthread_is_the_same_key_in_every_command(name, monkeypatch, tmp_path):
    args, target, index, nthread = COMMANDS[name]
    monkeypatch.setattr(target, _stand_in(index))
    result = CliRunner().invoke(cli, [*args, "--set", "env.sim.nthread=1", *_out(name, tmp_path)])
    assert isinstance(result.exception, Captured), result.output
    assert nthread(result.exception.value) == 1


@pytest.mark.parametrize("name", list(COMMANDS))
def test_an_unknown_key_is_one_line_with_the_sections_keys(name, tmp_path):
    args = COMMANDS[name][0]
    result = CliRunner().invoke(cli, [*args, "--set", "env.sim.nthred=1", *_out(name, tmp_path)])
    assert result.exit_code != 0
    lines = result.output.strip().splitlines()
    assert len(lines) == 1, result.output
    assert lines[0].startswith("Error: env.sim.nthred: unknown key in section env.sim (SimConfig)")
    assert "env.sim.backend" in lines[0] and "did you mean 'env.sim.nthread'" in lines[0]
    assert "num_envs" not in lines[0]

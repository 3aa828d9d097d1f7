"""Dataclass configs: YAML round trip, --set overrides with type conversion, clear errors."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Literal

import pytest

from sparsetrav.core.config import (
    ConfigError,
    apply_overrides,
    dump_yaml,
    from_data,
    load_yaml,
    save_yaml,
    to_data,
)


class Mode(enum.Enum):
    TRAIN = "train"
    VALIDATE = "validate"


@dataclass(frozen=True)
class Noise:
    range_sigma: float = 0.02  # [m]
    edge_probs: tuple[float, float] = (0.05, 0.20)


@dataclass(frozen=True)
class Lidar:
    noise: Noise = field(default_factory=Noise)
    rate_hz: float = 10.0
    decimation: int = 4
    crop: Literal["upper", "full"] = "upper"
    mode: Mode = Mode.TRAIN
    gate: tuple[float, ...] = (0.3, 1.5)


@dataclass
class Experiment:
    lidar: Lidar = field(default_factory=Lidar)
    seed: int = 0
    name: str = "run"
    resume: str | None = None
    tags: list[str] = field(default_factory=list)
    enabled: bool = True


def test_yaml_round_trip(tmp_path):
    cfg = apply_overrides(Experiment(), ["lidar.noise.range_sigma=0.03", "tags=[a, b]",
                                         "lidar.mode=validate", "resume=runs/x"])
    path = save_yaml(cfg, tmp_path / "cfg.yaml")
    assert load_yaml(Experiment, path) == cfg
    assert from_data(Experiment, to_data(cfg)) == cfg
    assert "range_sigma: 0.03" in dump_yaml(cfg)


def test_override_converts_types():
    cfg = apply_overrides(Experiment(), ["lidar.rate_hz=20", "lidar.decimation=2",
                                         "lidar.noise.edge_probs=[0.1, 0.3]", "enabled=false",
                                         "lidar.crop=full", "resume=null"])
    assert cfg.lidar.rate_hz == 20.0 and isinstance(cfg.lidar.rate_hz, float)
    assert cfg.lidar.decimation == 2
    assert cfg.lidar.noise.edge_probs == (0.1, 0.3)
    assert cfg.enabled is False and cfg.lidar.crop == "full" and cfg.resume is None
    assert Experiment().lidar.rate_hz == 10.0  # the default object is untouched
    # YAML 1.1 reads 3e-4 (no dot) as a string; a float field takes it as the number.
    cfg = apply_overrides(Experiment(), ["lidar.rate_hz=3e-4",
                                         "lidar.noise.edge_probs=[1e-2, 2E-1]"])
    assert cfg.lidar.rate_hz == 3e-4 and cfg.lidar.noise.edge_probs == (0.01, 0.2)


@pytest.mark.parametrize(("override", "key", "expected", "suggestion"), [
    ("lidar.noise.range_sigm=0.1", "lidar.noise.range_sigm", None, "lidar.noise.range_sigma"),
    ("lidar.nois.range_sigma=0.1", "lidar.nois.range_sigma", None, "lidar.noise.range_sigma"),
    ("sed=3", "sed", None, "seed"),
    ("seed=1.5", "seed", "int", None),
    ("lidar.rate_hz=fast", "lidar.rate_hz", "float", None),
    ("enabled=3", "enabled", "bool", None),
    ("lidar.noise.edge_probs=[0.1]", "lidar.noise.edge_probs", "tuple[float, float]", None),
    ("lidar.crop=uper", "lidar.crop", "one of 'upper', 'full'", "upper"),
])
def test_bad_override_names_key_expected_type_and_closest(override, key, expected, suggestion):
    with pytest.raises(ConfigError) as info:
        apply_overrides(Experiment(), [override])
    err = info.value
    assert err.key == key
    if expected:
        assert err.expected == expected
    if suggestion:
        assert err.suggestion == suggestion
        assert suggestion in str(err)


def test_override_syntax_errors():
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        apply_overrides(Experiment(), ["seed"])
    with pytest.raises(ConfigError, match="not a section"):
        apply_overrides(Experiment(), ["seed.x=1"])


def test_unknown_key_in_yaml_file(tmp_path):
    (tmp_path / "c.yaml").write_text("lidar:\n  rate_hzz: 5\n")
    with pytest.raises(ConfigError) as info:
        load_yaml(Experiment, tmp_path / "c.yaml")
    assert info.value.key == "lidar.rate_hzz" and info.value.suggestion == "lidar.rate_hz"


def test_missing_file_names_the_path(tmp_path):
    with pytest.raises(ConfigError, match="file not found"):
        load_yaml(Experiment, tmp_path / "nope.yaml")

"""Encoder parameter counts (paper's ablation table) and output shapes on both grids."""

import pytest
import torch

from sparsetrav.core.plugins import EncoderSpec
from sparsetrav.perception.encoders import (
    BRACHIATION_GRID,
    DUCKING_GRID,
    ENCODER_SPECS,
    build_encoder,
)

# (paper's count, the exact count of the defaults on the 36 x 35 grid, encoder alone)
COUNTS = {"ame2": (13_800, 13_824), "cnn": (106_700, 107_972), "mlp": (1_310_000, 1_294_184)}


def _params(module: torch.nn.Module) -> int:
    return sum(p.numel() for p in module.parameters())


@pytest.mark.parametrize("name", sorted(COUNTS))
def test_parameter_counts_match_paper(name):
    paper, exact = COUNTS[name]
    n = _params(build_encoder(name, grid_shape=BRACHIATION_GRID, proprio_dim=128))
    assert abs(n - paper) <= 0.10 * paper, (name, n, paper)
    assert n == exact, f"{name} changed size: {n} (was {exact}); update the docs and this test"


def test_blind_has_nothing():
    enc = build_encoder("blind")
    assert _params(enc) == 0
    assert enc(torch.zeros(3, *BRACHIATION_GRID, 4)).shape == (3, 0)


@pytest.mark.parametrize("grid", [BRACHIATION_GRID, DUCKING_GRID], ids=["brach", "duck"])
@pytest.mark.parametrize("name", ["ame2", "cnn", "mlp", "blind"])
def test_shapes_on_both_grids(name, grid):
    enc = build_encoder(name, grid_shape=grid, proprio_dim=128)
    out = enc(-torch.ones(2, *grid, 4), torch.zeros(2, 128))
    assert out.shape == (2, enc.feature_dim)
    assert torch.isfinite(out).all()


def test_sizes_independent_of_grid_where_documented():
    for name in ("ame2", "cnn"):
        a = _params(build_encoder(name, grid_shape=BRACHIATION_GRID))
        assert a == _params(build_encoder(name, grid_shape=DUCKING_GRID)), name


def test_specs_are_registry_ready():
    assert [s.name for s in ENCODER_SPECS] == ["ame2", "cnn", "mlp", "blind"]
    for spec in ENCODER_SPECS:
        assert isinstance(spec, EncoderSpec)
        assert isinstance(spec.build(), torch.nn.Module)
    with pytest.raises(TypeError, match="no config fields"):
        build_encoder("ame2", {"bogus": 1})
    with pytest.raises(KeyError, match="no encoder named 'transformer'"):
        build_encoder("transformer")

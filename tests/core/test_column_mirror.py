"""ColumnMirror: the signed column permutation the env's and the tasks' mirrors are built of."""

import pytest
import torch

from sparsetrav.core.sim.mirror import AXIAL, POLAR, QUAT, ColumnMirror, mirror_vectors


def _bits(x: torch.Tensor) -> torch.Tensor:
    return x.view(torch.int64)


def test_vectors_match_mirror_vectors_bit_for_bit():
    x = torch.randn(5, 12, dtype=torch.float64)
    x[0, :2] = torch.tensor([0.0, -0.0])
    for factors in (POLAR, AXIAL):
        got = ColumnMirror.vectors(factors, count=4)(x)
        assert torch.equal(_bits(got), _bits(mirror_vectors(x, factors)))
    q = x[:, :8]
    assert torch.equal(_bits(ColumnMirror.vectors(QUAT, 2)(q)), _bits(mirror_vectors(q, QUAT)))


def test_join_swap_and_kept_columns():
    m = ColumnMirror.join(ColumnMirror(negate=(1,), width=2), 1,
                          ColumnMirror(negate=(0,), swap=((0, 1),)))
    assert m == ColumnMirror(negate=(1, 3), swap=((3, 4),), width=5)
    x = torch.arange(6.0)[None]
    assert m(x).tolist() == [[0.0, -1.0, 2.0, -4.0, 3.0, 5.0]]  # column 5 is past the width
    with pytest.raises(ValueError, match="applied to"):
        m(torch.zeros(1, 3))
    with pytest.raises(ValueError, match="more than one swap pair"):
        ColumnMirror(swap=((0, 1), (1, 2)))

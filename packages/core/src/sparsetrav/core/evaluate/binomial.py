"""Confidence intervals of a success rate: the Clopper-Pearson (exact) binomial interval.

For k successes in n trials at confidence 1 − α, the bounds are the beta quantiles

    lo = B(α/2; k, n − k + 1)        (0 when k = 0)
    hi = B(1 − α/2; k + 1, n − k)    (1 when k = n)

i.e. the p at which P(X ≥ k | p) = α/2 and P(X ≤ k | p) = α/2. Exact rather than
Wilson because the scoreboard's rates sit near 0 % at the hard levels, where the
normal-based intervals undercover; at k = 0 the upper bound is 1 − (α/2)^(1/n)
(2.84 % for 0 of 128).
"""

from __future__ import annotations

from scipy.stats import beta

METHOD = "clopper-pearson"


def clopper_pearson(successes: int, trials: int, confidence: float = 0.95
                    ) -> tuple[float, float]:
    """(lo, hi) in [0, 1] for ``successes`` of ``trials``; see the module docstring."""
    if trials < 1 or not 0 <= successes <= trials:
        raise ValueError(f"clopper_pearson: need 0 <= successes <= trials, trials >= 1; got "
                         f"{successes} of {trials}")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"clopper_pearson: confidence={confidence} must lie in (0, 1)")
    tail = (1.0 - confidence) / 2.0
    k, n = successes, trials
    lo = 0.0 if k == 0 else float(beta.ppf(tail, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(1.0 - tail, k + 1, n - k))
    return lo, hi

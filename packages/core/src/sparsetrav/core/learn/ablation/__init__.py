"""``sparsetrav ablate encoders``: the paper's perception-encoder / auxiliary-loss ablation.

Students with each encoder (AME-2 + centerline aux, AME-2, CNN, MLP, blind) are
distilled from the same teachers with the same data budget (stage i only:
same iterations, envs and steps per iteration, same seed), then judged on
held-out rollouts: BC loss per phase, and the centerline probe, a linear
decoder fit post hoc on each student's GRU states (:mod:`.probe`).
"""

from sparsetrav.core.learn.ablation.probe import ProbeData, collect_probe_data, fit_linear_probe
from sparsetrav.core.learn.ablation.runner import (
    ENCODER_VARIANTS,
    EncoderVariant,
    ablate_encoders,
)

__all__ = ["ENCODER_VARIANTS", "EncoderVariant", "ProbeData", "ablate_encoders",
           "collect_probe_data", "fit_linear_probe"]

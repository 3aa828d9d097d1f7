"""Evaluation suites of policies (``sparsetrav evaluate``); see :mod:`.suite`."""

from sparsetrav.core.evaluate.parts import Configuration, PartScorer, SuitePart
from sparsetrav.core.evaluate.policies import resolve_policy
from sparsetrav.core.evaluate.profile import ValidationProfile
from sparsetrav.core.evaluate.suite import Sim2SimConfig, run_parts, run_sim2sim

__all__ = ["Configuration", "PartScorer", "Sim2SimConfig", "SuitePart", "ValidationProfile",
           "resolve_policy", "run_parts", "run_sim2sim"]

"""Exported-policy format (metadata JSON + ONNX/TorchScript), loaders and baseline policies.

Core never imports the training packages: the exporters (e.g.
``sparsetrav.perception.export``) write this format, and everything here reads it.
"""

from sparsetrav.core.policy.loaders import (
    ExportedPolicy,
    OnnxPolicy,
    Policy,
    RandomPolicy,
    TorchScriptPolicy,
    ZeroPolicy,
    load_policy,
)
from sparsetrav.core.policy.metadata import (
    FORMAT_VERSION,
    METADATA_FILE,
    MetadataError,
    PolicyMetadata,
    check_compatible,
    check_joint_order,
    metadata_from_env,
)

__all__ = [
    "FORMAT_VERSION",
    "METADATA_FILE",
    "ExportedPolicy",
    "MetadataError",
    "OnnxPolicy",
    "Policy",
    "PolicyMetadata",
    "RandomPolicy",
    "TorchScriptPolicy",
    "ZeroPolicy",
    "check_compatible",
    "check_joint_order",
    "load_policy",
    "metadata_from_env",
]

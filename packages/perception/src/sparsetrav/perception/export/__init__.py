"""Export of trained perception policies (the student) to the core policy format."""

from sparsetrav.core.policy import load_policy
from sparsetrav.perception.export.student import (
    ONNX_FILE,
    ONNX_OPSET,
    TORCHSCRIPT_FILE,
    check_student,
    export_student,
)
from sparsetrav.perception.export.untrained import export_untrained_student

__all__ = ["ONNX_FILE", "ONNX_OPSET", "TORCHSCRIPT_FILE", "check_student", "export_student",
           "export_untrained_student", "load_policy"]

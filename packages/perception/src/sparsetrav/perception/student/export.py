"""Export wrappers of the student: one deterministic step with an explicit GRU state.

Both copy the live modules (as rsl-rl's own export wrappers do) so exporting
never changes the training model. ``StudentOnnx`` (``as_onnx``) is pure:
``(obs (1, Dp + Dc), lidar (1, A, E, 4), h_in (L, 1, H)) -> (actions, h_out)``,
the form a deploy loop and onnxruntime want. ``StudentJit`` (``as_jit``, what
rsl-rl's runner scripts) keeps the state in a buffer: ``forward(obs, lidar)``
and ``reset()``.
"""

from __future__ import annotations

import copy
from typing import Any, Protocol

import torch
import torch.nn as nn

from sparsetrav.perception.encoders.grid import NUM_CHANNELS


class ExportableStudent(Protocol):
    """What the wrappers copy from a student (``PerceptiveStudent`` has all of it)."""

    obs_normalizer: nn.Module
    fusion: nn.Module
    rnn: Any  # rsl-rl's RNN module; its ``.rnn`` is the torch GRU
    mlp: nn.Module
    distribution: Any  # rsl-rl's output distribution, or None
    obs_dim: int
    grid_shape: tuple[int, ...]


class _StudentStep(nn.Module):
    """Copied modules and the shared step."""

    is_recurrent = True  # no annotation: TorchScript cannot resolve postponed ones

    def __init__(self, model: ExportableStudent) -> None:
        super().__init__()
        self.obs_normalizer = copy.deepcopy(model.obs_normalizer)
        self.fusion = copy.deepcopy(model.fusion)
        self.rnn = copy.deepcopy(model.rnn.rnn)  # the torch GRU, without rsl-rl's state logic
        self.mlp = copy.deepcopy(model.mlp)
        if model.distribution is not None:
            self.deterministic_output = model.distribution.as_deterministic_output_module()
        else:
            self.deterministic_output = nn.Identity()
        self.input_size = model.obs_dim
        self.grid_shape = model.grid_shape
        self.hidden_size = self.rnn.hidden_size
        self.num_layers = self.rnn.num_layers

    def step(self, obs: torch.Tensor, lidar: torch.Tensor,
             h_in: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        x = self.fusion(self.obs_normalizer(obs), lidar)
        out, h_out = self.rnn(x.unsqueeze(0), h_in)
        return self.deterministic_output(self.mlp(out.squeeze(0))), h_out


class StudentOnnx(_StudentStep):
    """``(obs, lidar, h_in) -> (actions, h_out)``, with rsl-rl's export attributes."""

    def __init__(self, model: ExportableStudent, verbose: bool = False) -> None:
        super().__init__(model)
        self.verbose = verbose

    def forward(self, obs: torch.Tensor, lidar: torch.Tensor,
                h_in: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.step(obs, lidar, h_in)

    def get_dummy_inputs(self) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        a, e = self.grid_shape
        return (torch.zeros(1, self.input_size), -torch.ones(1, a, e, NUM_CHANNELS),
                torch.zeros(self.num_layers, 1, self.hidden_size))

    @property
    def input_names(self) -> list[str]:
        return ["obs", "lidar", "h_in"]

    @property
    def output_names(self) -> list[str]:
        return ["actions", "h_out"]


class StudentJit(_StudentStep):
    """Stateful single-env policy for TorchScript: ``forward(obs, lidar) -> actions``."""

    def __init__(self, model: ExportableStudent) -> None:
        super().__init__(model)
        self.register_buffer("hidden_state", torch.zeros(self.num_layers, 1, self.hidden_size))

    def forward(self, obs: torch.Tensor, lidar: torch.Tensor) -> torch.Tensor:
        actions, h = self.step(obs, lidar, self.hidden_state)
        self.hidden_state[:] = h
        return actions

    @torch.jit.export
    def reset(self) -> None:
        self.hidden_state[:] = 0.0

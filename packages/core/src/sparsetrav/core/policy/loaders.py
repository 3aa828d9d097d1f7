"""Policies the evaluation suite can run: exported (ONNX, TorchScript) and baselines.

Protocol (:class:`Policy`) — what ``sparsetrav evaluate`` needs of any policy:

* ``reset(num_envs)``: start fresh episodes for ``num_envs`` envs (zero state);
* ``act(obs) -> actions``: ``obs`` is the env's observation TensorDict
  (``(N, ...)`` groups), the result ``(N, A)`` float32 raw actions (the env
  scales and offsets them; see :mod:`~sparsetrav.core.policy.metadata`).

An exported policy folder holds ``metadata.json`` and the files it names
(``files.onnx``, ``files.torchscript``). Both formats run one explicit-state
step ``(obs (B, D), lidar (B, A, E, 4), h_in (L, B, H)) -> (actions (B, A),
h_out (L, B, H))``; the loader keeps ``h`` between calls. Loading the ONNX file
needs onnxruntime only (not the package that trained the policy); TorchScript
needs torch only.
"""

from __future__ import annotations

import pathlib
import warnings
from typing import Protocol, runtime_checkable

import numpy as np
import torch
from tensordict import TensorDict

from sparsetrav.core.checkpoints import unreadable
from sparsetrav.core.policy.metadata import MetadataError, PolicyMetadata


@runtime_checkable
class Policy(Protocol):
    def reset(self, num_envs: int) -> None: ...

    def act(self, obs: TensorDict) -> torch.Tensor: ...


class ExportedPolicy:
    """Common part of the ONNX and TorchScript loaders: input assembly and the GRU state.

    Attributes:
        metadata: the :class:`PolicyMetadata` read beside the file.
        h: ``(L, N, H)`` float32 GRU state of the current episodes.
    """

    format: str = ""

    def __init__(self, metadata: PolicyMetadata) -> None:
        self.metadata = metadata
        rec = metadata.recurrent
        self.num_layers, self.hidden_size = int(rec["num_layers"]), int(rec["hidden_size"])
        self.input_order = tuple(metadata.observation["input_order"])
        self.lidar_group = metadata.observation.get("lidar_group")
        self.h = np.zeros((self.num_layers, 1, self.hidden_size), dtype=np.float32)

    def reset(self, num_envs: int = 1) -> None:
        self.h = np.zeros((self.num_layers, num_envs, self.hidden_size), dtype=np.float32)

    def inputs(self, obs: TensorDict) -> tuple[np.ndarray, np.ndarray]:
        """``(obs_1d (N, D), lidar (N, A, E, 4))`` float32 from the observation groups."""
        groups = self.metadata.observation["groups"]
        have = set(obs.keys())  # a TensorDict does not support ``in`` directly
        for g in (*self.input_order, *([self.lidar_group] if self.lidar_group else [])):
            if g not in have:
                raise MetadataError(f"the observations lack group {g!r} that the policy reads "
                                    f"(metadata.observation.groups); they have {sorted(have)}")
            if list(obs[g].shape[1:]) != list(groups[g]):
                raise MetadataError(f"observation group {g!r} is {list(obs[g].shape[1:])} per "
                                    f"env, the policy wants {groups[g]}")
        x = torch.cat([obs[g].float() for g in self.input_order], dim=-1).cpu().numpy()
        lidar = obs[self.lidar_group].float().cpu().numpy() if self.lidar_group else None
        return x, lidar

    def act(self, obs: TensorDict) -> torch.Tensor:
        x, lidar = self.inputs(obs)
        if self.h.shape[1] != x.shape[0]:
            raise ValueError(f"policy was reset for {self.h.shape[1]} envs but got {x.shape[0]} "
                             "observations; call reset(num_envs) first")
        actions, self.h = self.step_state(x, lidar, self.h)
        return torch.from_numpy(np.ascontiguousarray(actions, dtype=np.float32))

    step = act  # the name a deploy loop uses

    def step_state(self, obs: np.ndarray, lidar: np.ndarray, h: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
        """One explicit-state step (float32 arrays, shapes as in the module docstring)."""
        raise NotImplementedError


class OnnxPolicy(ExportedPolicy):
    """The ONNX file in onnxruntime (CPU). A file exported with a fixed batch of 1 is
    stepped env by env."""

    format = "onnx"

    def __init__(self, path: pathlib.Path, metadata: PolicyMetadata) -> None:
        super().__init__(metadata)
        try:
            import onnxruntime as ort
        except ImportError as exc:  # pragma: no cover - the dev venv has it
            raise ImportError("loading an ONNX policy needs onnxruntime "
                              "(pip install onnxruntime)") from exc
        options = ort.SessionOptions()
        options.intra_op_num_threads = 1  # the sim uses the cores; one env batch is small
        try:
            self.session = ort.InferenceSession(str(path), options,
                                                providers=["CPUExecutionProvider"])
        except Exception as exc:  # onnxruntime's errors are not one type
            raise unreadable(path, exc, "ONNX policy", zip_based=False) from exc
        names = [i.name for i in self.session.get_inputs()]
        want = list(metadata.io["inputs"])
        if names != want:
            raise MetadataError(f"{path.name} has inputs {names}, metadata.io.inputs says "
                                f"{want}; re-export the policy")
        batch = self.session.get_inputs()[0].shape[0]
        self.fixed_batch = batch if isinstance(batch, int) else None

    def step_state(self, obs, lidar, h):
        names = self.metadata.io["inputs"]
        if self.fixed_batch is None or self.fixed_batch == obs.shape[0]:
            feed = dict(zip(names, (obs, lidar, h), strict=True))
            actions, h_out = self.session.run(None, feed)
            return actions, h_out
        acts, hs = [], []
        for i in range(obs.shape[0]):
            feed = dict(zip(names, (obs[i:i + 1], lidar[i:i + 1], h[:, i:i + 1]), strict=True))
            a, hi = self.session.run(None, feed)
            acts.append(a)
            hs.append(hi)
        return np.concatenate(acts, axis=0), np.concatenate(hs, axis=1)


class TorchScriptPolicy(ExportedPolicy):
    """The TorchScript file (``torch.jit.load``), ``forward(obs, lidar, h_in)``."""

    format = "torchscript"

    def __init__(self, path: pathlib.Path, metadata: PolicyMetadata) -> None:
        super().__init__(metadata)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # torch.jit's deprecation notice
            try:
                self.module = torch.jit.load(str(path), map_location="cpu").eval()
            except Exception as exc:  # a bad file to the user, whatever the type
                raise unreadable(path, exc, "TorchScript policy") from exc

    def step_state(self, obs, lidar, h):
        with torch.no_grad():
            actions, h_out = self.module(torch.from_numpy(obs), torch.from_numpy(lidar),
                                         torch.from_numpy(np.ascontiguousarray(h)))
        return actions.numpy(), h_out.numpy()


def load_policy(path: pathlib.Path | str, format: str | None = None) -> ExportedPolicy:
    """An exported policy from its folder (or a file in it), ONNX unless ``format`` or the
    file's suffix says TorchScript. Reads and checks ``metadata.json``."""
    path = pathlib.Path(path)
    folder = path if path.is_dir() else path.parent
    meta = PolicyMetadata.read(folder)
    if not path.is_dir():
        format = format or ("onnx" if path.suffix == ".onnx" else "torchscript")
    format = format or ("onnx" if "onnx" in meta.files else "torchscript")
    key = {"onnx": "onnx", "torchscript": "torchscript", "ts": "torchscript"}.get(format)
    if key is None:
        raise ValueError(f"format={format!r}: choose 'onnx' or 'torchscript'")
    if key not in meta.files:
        raise MetadataError(f"metadata.files has no {key!r} entry ({meta.files}); export it")
    file = folder / meta.files[key]
    if not file.is_file():
        raise MetadataError(f"metadata.files.{key}={meta.files[key]!r} but {file} is missing")
    return OnnxPolicy(file, meta) if key == "onnx" else TorchScriptPolicy(file, meta)


# -- baselines ----------------------------------------------------------------------------


class ZeroPolicy:
    """Always zero action: holds the task's nominal pose (``env.action_offset``). The floor."""

    def __init__(self, num_actions: int) -> None:
        self.num_actions = num_actions

    def reset(self, num_envs: int) -> None:
        pass

    def act(self, obs: TensorDict) -> torch.Tensor:
        return torch.zeros(obs.batch_size[0], self.num_actions)


class RandomPolicy:
    """Uniform actions in ±``amplitude`` (seeded), a noisy floor."""

    def __init__(self, num_actions: int, amplitude: float = 1.0, seed: int = 0) -> None:
        self.num_actions, self.amplitude = num_actions, amplitude
        self.gen = torch.Generator().manual_seed(seed)

    def reset(self, num_envs: int) -> None:
        pass

    def act(self, obs: TensorDict) -> torch.Tensor:
        u = torch.rand(obs.batch_size[0], self.num_actions, generator=self.gen)
        return self.amplitude * (2.0 * u - 1.0)

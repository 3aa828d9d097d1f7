"""The perceptive student as an rsl-rl model: lidar encoder + proprio/command embedding + GRU.

Extends ``rsl_rl.models.RNNModel`` (rsl-rl 5.5.1), so ``Distillation`` and
``PPO`` drive it like their own recurrent models. Name it in a runner config as
``{"class_name": "sparsetrav.perception.student.model:PerceptiveStudent", ...}``
(``StudentConfig.rsl_rl_cfg()`` writes that dict).

Per step::

    proprio (B, 300) --normalize--> proprio MLP --> (B, 112) --+--> state (B, 128)
    command (B, 3)   --normalize--> command MLP --> (B, 16)  --+       |
    lidar (B, A, E, 4) ---------> encoder(lidar, state) --> (B, F)     |
                        [features, state] --> GRU (256) --> action MLP --> (B, 23)
                                                        `-> centerline decoder (B, 6), aux only

Overridden from ``RNNModel``/``MLPModel``:

* ``__init__``: also builds the embeddings, the encoder (by name, from the
  plugin registry) and re-creates ``self.rnn`` for the fused input width
  (``RNNModel`` sizes it for the concatenated 1D groups).
* ``_get_obs_dim``: accepts the 3D lidar group beside the 1D groups; the 1D
  groups (proprio first, command last) are what ``obs_normalizer`` and
  ``update_normalization`` see (the lidar is never normalized).
* ``get_latent``: embeds, encodes, runs the GRU (rsl-rl's ``RNN`` wrapper: its
  own hidden state per step, or a padded ``(T, B, ...)`` batch with ``masks``
  and ``hidden_state``), and keeps the result in ``last_latent`` for the
  centerline decoder. Unlike ``RNNModel`` the time axis is squeezed only in
  step mode, so a padded batch with T = 1 keeps its shape.
* ``as_jit`` / ``as_onnx``: export wrappers with the lidar as a second input
  and the GRU state explicit (ONNX) or held in a buffer (TorchScript).

Inherited unchanged: ``forward`` (with ``stochastic_output`` and the output
distribution), ``reset(dones, hidden_state)``, ``get_hidden_state``,
``detach_hidden_state``, ``update_normalization``, the distribution properties.

Contract notes: rsl-rl's ``RNN`` ignores ``hidden_state`` in step mode (it uses
the one it holds; set it with ``reset(hidden_state=h)``), so the explicit-state
single step is :meth:`step`. ``Distillation`` only computes the BC loss; the
centerline loss needs a subclass that adds
``centerline_loss(student.predict_centerline(), target)``
after each student forward.
"""

from __future__ import annotations

import torch
import torch.nn as nn
from rsl_rl.models import RNNModel
from rsl_rl.modules import MLP, RNN, HiddenState
from tensordict import TensorDict

from sparsetrav.perception.encoders.ame2 import Ame2Encoder
from sparsetrav.perception.encoders.grid import NUM_CHANNELS, GridEncoder
from sparsetrav.perception.encoders.specs import build_encoder
from sparsetrav.perception.student.centerline import CenterlineDecoder
from sparsetrav.perception.student.export import StudentJit, StudentOnnx


class StateFusion(nn.Module):
    """``(x1d (B, Dp + Dc) normalized, lidar (B, A, E, 4)) -> (B, F + Ep + Ec)``.

    The GRU input: [encoder features, proprio embedding, command embedding]. The
    embeddings also form the encoder's query input (P = Ep + Ec).
    """

    def __init__(self, proprio_dim: int, command_dim: int, encoder: GridEncoder,
                 proprio_hidden_dims: tuple[int, ...], proprio_embed_dim: int,
                 command_hidden_dims: tuple[int, ...], command_embed_dim: int,
                 activation: str) -> None:
        super().__init__()
        self.proprio_dim = proprio_dim
        self.proprio_net = MLP(proprio_dim, proprio_embed_dim, list(proprio_hidden_dims),
                               activation, last_activation=activation)
        self.command_net = MLP(command_dim, command_embed_dim, list(command_hidden_dims),
                               activation, last_activation=activation)
        self.encoder = encoder
        self.state_dim = proprio_embed_dim + command_embed_dim
        self.output_dim = encoder.feature_dim + self.state_dim

    def embed(self, x1d: torch.Tensor) -> torch.Tensor:
        """``(B, Dp + Dc) -> (B, Ep + Ec)``."""
        p = self.proprio_dim
        return torch.cat([self.proprio_net(x1d[:, :p]), self.command_net(x1d[:, p:])], dim=-1)

    def forward(self, x1d: torch.Tensor, lidar: torch.Tensor) -> torch.Tensor:
        state = self.embed(x1d)
        return torch.cat([self.encoder(lidar, state), state], dim=-1)


class PerceptiveStudent(RNNModel):
    """The student policy; see the module docstring for the rsl-rl contract."""

    def __init__(
        self,
        obs: TensorDict,
        obs_groups: dict[str, list[str]],
        obs_set: str,
        output_dim: int,
        hidden_dims: tuple[int, ...] | list[int] = (256, 128),
        activation: str = "elu",
        obs_normalization: bool = True,
        distribution_cfg: dict | None = None,
        rnn_type: str = "gru",
        rnn_hidden_dim: int = 256,
        rnn_num_layers: int = 1,
        encoder: str = "ame2",
        encoder_cfg: dict | None = None,
        lidar_group: str = "lidar",
        command_group: str = "command",
        proprio_dim: int | None = None,
        command_dim: int | None = None,
        proprio_hidden_dims: tuple[int, ...] | list[int] = (256,),
        proprio_embed_dim: int = 112,
        command_hidden_dims: tuple[int, ...] | list[int] = (32,),
        command_embed_dim: int = 16,
        centerline_hidden_dims: tuple[int, ...] | list[int] = (64,),
    ) -> None:
        """Args as ``RNNModel`` (GRU only), plus the encoder name/overrides, the group
        names, the expected proprio/command widths (checked against ``obs`` when
        given) and the embedding and centerline-decoder sizes."""
        if rnn_type.lower() != "gru":
            raise ValueError("PerceptiveStudent uses a GRU (its export carries one state tensor)")
        # Read by _get_obs_dim, which MLPModel.__init__ calls.
        self.lidar_group = lidar_group
        self.command_group = command_group
        super().__init__(obs, obs_groups, obs_set, output_dim, hidden_dims, activation,
                         obs_normalization, distribution_cfg, "gru", rnn_hidden_dim,
                         rnn_num_layers)
        for name, want, got in (("proprio_dim", proprio_dim, self.proprio_dim),
                                ("command_dim", command_dim, self.command_dim)):
            if want is not None and want != got:
                raise ValueError(f"{name}={want} in the config, but the observations give {got}")
        enc = build_encoder(encoder, encoder_cfg, grid_shape=self.grid_shape,
                            proprio_dim=proprio_embed_dim + command_embed_dim)
        self.encoder_name = encoder
        self.fusion = StateFusion(self.proprio_dim, self.command_dim, enc,
                                  tuple(proprio_hidden_dims), proprio_embed_dim,
                                  tuple(command_hidden_dims), command_embed_dim, activation)
        # RNNModel sized its GRU for the raw 1D groups; ours reads the fused vector.
        self.rnn = RNN(self.fusion.output_dim, rnn_hidden_dim, rnn_num_layers, "gru")
        self.centerline = CenterlineDecoder(rnn_hidden_dim, tuple(centerline_hidden_dims),
                                            activation)
        self.last_latent: torch.Tensor | None = None

    # --- observation layout -------------------------------------------------------------
    def _get_obs_dim(self, obs: TensorDict, obs_groups: dict[str, list[str]],
                     obs_set: str) -> tuple[list[str], int]:
        """1D groups (proprio ..., command) and their width; checks the lidar group."""
        active = list(obs_groups[obs_set])
        for group in (self.lidar_group, self.command_group):
            if group not in active:
                raise ValueError(f"observation set {obs_set!r} = {active} lacks group {group!r}")
        lidar = obs[self.lidar_group]
        if lidar.dim() != 4 or lidar.shape[-1] != NUM_CHANNELS:
            raise ValueError(f"lidar group {self.lidar_group!r} must be (B, A, E, 4), got "
                             f"{tuple(lidar.shape)}")
        self.grid_shape = (int(lidar.shape[1]), int(lidar.shape[2]))
        proprio_groups = [g for g in active if g not in (self.lidar_group, self.command_group)]
        if not proprio_groups:
            raise ValueError(f"observation set {obs_set!r} has no proprioception group")
        for g in [*proprio_groups, self.command_group]:
            if obs[g].dim() != 2:
                raise ValueError(f"group {g!r} must be 1D per env, got {tuple(obs[g].shape)}")
        self.proprio_dim = sum(int(obs[g].shape[-1]) for g in proprio_groups)
        self.command_dim = int(obs[self.command_group].shape[-1])
        return [*proprio_groups, self.command_group], self.proprio_dim + self.command_dim

    def cat_1d(self, obs: TensorDict) -> torch.Tensor:
        """The raw (unnormalized) 1D input ``(..., Dp + Dc)`` that :meth:`step` takes."""
        return torch.cat([obs[g] for g in self.obs_groups], dim=-1)

    # --- forward --------------------------------------------------------------------------
    def get_latent(self, obs: TensorDict, masks: torch.Tensor | None = None,
                   hidden_state: HiddenState = None) -> torch.Tensor:
        """GRU output ``(B, H)`` in step mode, ``(T, B, H)`` (unpadded) with masks."""
        x1d = self.obs_normalizer(self.cat_1d(obs))
        lidar = obs[self.lidar_group]
        lead = x1d.shape[:-1]  # (B,) or padded (T, num_trajectories)
        fused = self.fusion(x1d.reshape(-1, x1d.shape[-1]), lidar.reshape(-1, *lidar.shape[-3:]))
        latent = self.rnn(fused.view(*lead, -1), masks, hidden_state)
        if masks is None:
            latent = latent.squeeze(0)
        self.last_latent = latent
        return latent

    def predict_centerline(self, latent: torch.Tensor | None = None) -> torch.Tensor:
        """Centerline decoder on ``latent`` (default: the last forward's GRU output),
        ``(..., H) -> (..., 6)``; for the auxiliary loss."""
        latent = self.last_latent if latent is None else latent
        if latent is None:
            raise RuntimeError("no forward pass yet: nothing to decode")
        return self.centerline(latent)

    def step(self, obs_1d: torch.Tensor, lidar: torch.Tensor,
             h: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """One deterministic step with the GRU state explicit; touches no internal state.

        Args:
            obs_1d: ``(B, Dp + Dc)`` raw 1D groups (see :meth:`cat_1d`).
            lidar: ``(B, A, E, 4)``.
            h: ``(num_layers, B, H)`` GRU state (zeros at an episode start).

        Returns:
            action ``(B, num_actions)`` and the next state ``(num_layers, B, H)``.
        """
        fused = self.fusion(self.obs_normalizer(obs_1d), lidar)
        out, h_next = self.rnn.rnn(fused.unsqueeze(0), h)
        action = self.mlp(out.squeeze(0))
        if self.distribution is not None:
            action = self.distribution.deterministic_output(action)
        return action, h_next

    def attention(self, obs: TensorDict) -> torch.Tensor:
        """AME-2 attention weights ``(B, H, A, E)`` for one step (for visualization)."""
        encoder = self.fusion.encoder
        if not isinstance(encoder, Ame2Encoder):
            raise TypeError(f"encoder {self.encoder_name!r} has no attention")
        x1d = self.obs_normalizer(self.cat_1d(obs))
        return encoder.encode(obs[self.lidar_group], self.fusion.embed(x1d))[1]

    # --- export ---------------------------------------------------------------------------
    def as_jit(self) -> nn.Module:
        """TorchScript-ready copy holding the GRU state in a buffer (rsl-rl ``as_jit``)."""
        return StudentJit(self)

    def as_onnx(self, verbose: bool = False) -> nn.Module:
        """ONNX-ready copy with inputs (obs, lidar, h_in) and outputs (actions, h_out)."""
        return StudentOnnx(self, verbose)

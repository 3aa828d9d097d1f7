"""Lidar effects of the sysid library, the ``lidar`` replay channel and lidar log synthesis.

* :data:`library.LIDAR_EFFECTS`: ``lidar_range_bias``, ``lidar_range_noise``,
  ``lidar_edge_bleed``, ``lidar_beam_divergence``, ``lidar_edge_dropout``,
  ``lidar_spurious_returns``, ``lidar_frame_freeze``, ``lidar_latency`` (a frame
  time lag, replay only), ``lidar_mount_miscalibration``, ``lidar_mount_offset``;
  the others write the training noise model's config (registered through
  ``register_effects``).
* :mod:`casts`: the single-ray and footprint casts of the replay's candidates.
* :func:`build.lidar_channel`: the replay channel the finder runs when a log
  carries ``/lidar/points`` and ``/lidar/pose``.
* :func:`synth.synthesize_with_lidar`: synthetic logs with a lidar truth.

See docs/sysid.md.
"""

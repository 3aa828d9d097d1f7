"""The model-gap finder (``sparsetrav sysid``): what the simulation gets wrong, why, and the gain.

* :func:`analyze.analyze_log` reads a log, replays it per channel through the
  baseline (actuator, battery, dynamics windows in :mod:`.dynamics`, lidar from
  perception) and runs the stepwise search (:mod:`.finder`) over the effect
  library (:mod:`.library`, effects registered through ``register_effects``);
  :func:`output.write_outputs` writes ``summary.json``, ``fitted.yaml``, the
  report and plots.
* :func:`synth.synthesize` writes a synthetic log with hidden effects.
* :func:`extension.load_extension` reads a ``fitted.yaml`` for train /
  evaluate / render.

See docs/sysid.md.
"""

"""Build the ``lidar`` channel from a log: its scene, its declared lidar config, its frames."""

from __future__ import annotations

import pathlib

import mujoco

from sparsetrav.core.config.schema import from_data
from sparsetrav.core.logs import LogFormatError, RobotLog
from sparsetrav.perception.lidar.raycast import LidarConfig


def lidar_channel(log: RobotLog, library, scene_xml: str | None = None):
    """A :class:`~.channel.LidarChannel`, or ``(None, note)`` when the log has no lidar.

    The baseline is the log config's ``lidar`` key (a :class:`LidarConfig` as YAML;
    default the project's E1R with the training noise model). ``scene_xml``
    (``sysid --scene``) overrides the log's ``/sparsetrav/scene``.
    """
    from sparsetrav.perception.effects.channel import LidarChannel

    if log.lidar_t.size == 0:
        return None, "lidar channel skipped: the log has no /lidar/points"
    scene = scene_xml if scene_xml is not None else log.scene_xml
    if not scene:
        raise LogFormatError(f"log {log.path}: /lidar/points need the scene they saw; the log "
                             "has no /sparsetrav/scene (pass --scene scene.xml)")
    try:
        model = mujoco.MjModel.from_xml_string(scene)
    except ValueError as err:
        raise LogFormatError(f"log {log.path}: the scene MJCF does not compile ({err})") from None
    data = log.config.get("lidar")
    base = from_data(LidarConfig, data, "lidar") if isinstance(data, dict) else LidarConfig()
    return LidarChannel(log, model, base, library), None


def read_scene(path: str | pathlib.Path | None) -> str | None:
    return None if path is None else pathlib.Path(path).read_text()

"""An independent log generator for the sysid tests: data the finder did not make.

Nothing here imports the project's simulator, actuation, battery or lidar code
(``sparsetrav.core.actuation``, ``sparsetrav.core.sysid``, ``sparsetrav.core.sim``,
``sparsetrav.perception``); the bag is written with ``rosbags`` directly in the
documented log format (``sparsetrav.core.logs`` docstring, docs/sysid.md). What is
shared with the project is the robot's body (its MJCF, from the robot plugin's
model builder) and the vendor numbers (stand gains, actuator classes) the
project's joint table also carries. Modules:

* :mod:`.vendor`: the PM-01's vendor facts (joint order, stand gains, actuator classes).
* :mod:`.drive`: the drives (PD on the encoder, DC-motor envelope, per-joint errors,
  backlash, latency in continuous time) and the paper's battery equation.
* :mod:`.motion`: kinematic target trajectories (minimum-jerk moves between waypoints).
* :mod:`.cone_lidar`: a 16-ray cone lidar written from the E1R facts.
* :mod:`.bag`: the rosbag2 / MCAP writer.
* :mod:`.generate`: ``generate(out, hidden, seed)``, the stand run and the log.
"""

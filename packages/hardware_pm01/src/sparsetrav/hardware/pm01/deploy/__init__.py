"""Deploy an exported student to the PM-01 (docs/deploy.md; wire format docs/deploy_protocol.md).

``session.run_deploy`` runs one ``sparsetrav deploy POLICY`` session;
``runtime.DeployRuntime`` is the 50 Hz loop, ``supervisor.Supervisor`` the
safety checks, ``transport.SimTransport`` / ``udp.UdpTransport`` the two
transports (registered as hardware ``sim`` and ``udp``), ``sim_server`` the
``sparsetrav deploy sim-robot`` server and ``recorder.Recorder`` the log.
"""

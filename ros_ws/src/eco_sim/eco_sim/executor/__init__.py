"""The deterministic executor (a fixed sim clock over one core diagram) and the ``sim`` CLI.

``executor`` (the run loop, modes, services), ``wiring`` (one diagram from the components'
declared topics), ``settings`` (the ``eco_sim`` node's parameters), ``cli`` (``sim_main``),
``params_file`` (writes config/ros/*.yaml from a vehicle and a road file), ``run_config`` (the
configuration published on /eco_sim/config).
"""

"""The simulated Unitree A1 in MuJoCo (paper Sec. 3.2, App. B-C).

Core modules: ``a1`` (the robot's facts), ``mjcf`` and ``model`` (the MJCF and the MjModel),
``kinematics``, ``env`` (a batch of robots stepped with ``mujoco.rollout``), ``obs``, ``rewards``,
``privileged``, ``mirror``, ``dynamics`` (the presets, a registry by name), ``patterns`` (the
``wide`` training distribution), ``metrics`` (pure closed-loop measures), ``config`` (the frozen
configurations), ``rollout`` (templates -> measured results). Subpackages: ``controllers`` (the
controller boundary and the learned controllers by name), ``train`` (PPO, warm starts,
ablations) and ``benchmark`` (suites, goals, the benchmark run and the controller cards).

Rule: imports ``saytap_eval.language``, ``saytap_eval.registry``, ``saytap_eval.errors`` and
``saytap_eval.paths``; never harness, runs, report, experiment or cli. mujoco and torch are
imported inside functions only.
"""

"""The simulation: what happens between a validated scenario and a log.

``disturbances/`` one schema file per kind plus the compiled hooks they share, ``loop.py`` the compiled closed loop
(no allocation, no pydantic, no name lookups), ``driver.py`` the Python driver around it (build the plant, pack everything, run the loop in chunks,
stream the log, map divergence and signals to exit codes). The reference and the envelope are the task's
(:mod:`tvblf_cli.tasks`); MuJoCo's C functions for compiled code are the engine's (:mod:`tvblf_cli.engine`).
"""

"""The task: what the arm is asked to do.

``reference.py`` the desired joint trajectory and ``envelope.py`` the output constraint (each: its schema and its
compiled evaluation). The loop (:mod:`tvblf_cli.sim`) and the laws (:mod:`tvblf_cli.laws`) stand on this room; it
stands only on the shared field types (:mod:`tvblf_cli.scenario.types`) and on :mod:`tvblf_cli.engine`.
"""

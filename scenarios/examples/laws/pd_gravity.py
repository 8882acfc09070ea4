"""PD control with gravity compensation from the controller's model of the arm: a worked example of a model-based
law file (docs/laws.md), in plain numpy.

    tau = Kp (qd - q) + Kd (dqd - dq) + G(q)

``model`` is the controller's own MuJoCo model of the arm, built from the same arm file; ``model_error`` among
the parameters makes it differ from the plant. Its default here is a perfect model (the scenario
plugin_pd_gravity.yaml sets none); ``controller.params.model_error.mass_scale=1.1`` on the command line gives every
link a 10 % mass error.
"""


from tvblf_cli.laws import kit
from tvblf_cli.laws.params import per_joint

PARAMS = {
    "kp": per_joint(400.0),        # N m/rad
    "kd": per_joint(40.0),         # N m s/rad
    "model_error": {"mass_scale": 1.0, "armature": "plant"},
}
SIGNALS = {"gravity": "N m"}


def control(q, dq, qd, dqd, params, model, signals):
    kit.gravity(model, q, signals.gravity)
    return params.kp * (qd - q) + params.kd * (dqd - dq) + signals.gravity

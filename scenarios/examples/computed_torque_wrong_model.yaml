extends: computed_torque.yaml
name: computed_torque_wrong_model
description: >
  Computed torque on a wrong model: every link 20 % lighter than the plant's (mass and rotational inertia). The
  gravity and inertia mismatch becomes a steady tracking error, largest on joint 2, which carries the most gravity.
  Override controller.model_error.armature=none to also drop the drive inertia (the article's URDF-only model):
  the wrist joints then get almost no feedback gain.
controller:
  kind: computed_torque
  model_error: {mass_scale: 0.8, armature: plant}

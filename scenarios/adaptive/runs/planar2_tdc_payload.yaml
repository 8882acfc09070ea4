# The second arm: planar2 (tvblf_cli/robots/arms/planar2.xml, two links in a vertical plane), sin t on both joints,
# the article's wide envelope, a 1 kg payload at the flange from t = 3 s. Gains for its 0.3-2.7 kg m^2 inertias.
extends: ../../../configs/adaptive/conditions/payload.yaml
name: planar2_tdc_payload
robot: {model: planar2, armature: none, torque_limits: none}
disturbances:
  - {kind: payload, mass: 1.0, start: 3.0}
controller: {kind: tdc}

extends: [../../../configs/adaptive/conditions/pick_payload.yaml, ../../../configs/adaptive/methods/printed.yaml]
name: pick_payload_printed
# Not the designed network: its centres lie on the reference's orbit, one matrix for every joint, and the
# pick-and-place's joints follow different references (docs/canon.md section 5).

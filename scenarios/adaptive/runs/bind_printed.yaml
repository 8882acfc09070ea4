extends: [../../../configs/adaptive/conditions/bind.yaml, ../../../configs/adaptive/methods/printed.yaml]
name: bind_printed

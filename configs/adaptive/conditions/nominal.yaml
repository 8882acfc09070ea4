# The article's experiment as printed (configs/article.yaml): sin t on every joint, the wide affine envelope.
extends: ../../article.yaml
duration: 20.0

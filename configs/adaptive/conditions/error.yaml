# The nominal task; the run's controller.model_error (set by the claims file for the model-based laws) makes every
# link 20 % lighter in the controller's model than in the plant.
extends: nominal.yaml

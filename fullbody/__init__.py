"""Full multibody models in MuJoCo: load MJCF, apply scenario inputs, step, read named signals."""

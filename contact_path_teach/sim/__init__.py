"""MuJoCo side: the scene from a scenario, the controlled arm, sensors, sweeps, ground truth."""

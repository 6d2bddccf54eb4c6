"""Motion: the gait planner (deployable) and the reference motion generator (training only)."""

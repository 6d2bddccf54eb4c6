"""Every floor the robots walk on: the field scenes (``scenes``: flat, slopes, stairs, rough ground, boxes, each with
levels scaled by the robot's height), the random bumps of domain randomization (``randomized``), putting a height
field into a robot's model (``floor``) and the ground height under any point (``ground``)."""

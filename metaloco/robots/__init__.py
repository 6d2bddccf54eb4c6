"""Robots as data: templates, the procedural generator, leg kinematics, the MJCF builder, the importer."""

from metaloco.robots.spec import RobotSpec, load_robot, load_template, template_names

__all__ = ["RobotSpec", "load_robot", "load_template", "template_names"]

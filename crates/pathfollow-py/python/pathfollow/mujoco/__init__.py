"""MuJoCo plant models of the URDF arms, for closed-loop tests of the controller."""

from .model import TOOL_SITE, ArmPlantModel, build_model

__all__ = ["TOOL_SITE", "ArmPlantModel", "build_model"]

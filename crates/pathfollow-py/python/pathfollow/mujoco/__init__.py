"""MuJoCo as the plant: the URDF arms loaded into MuJoCo (:mod:`.model`) and the
scenario's controller closing the loop on them (:mod:`.loop`); ``python -m
pathfollow.mujoco Panda --out DIR`` writes what ``pathfollow run`` writes."""

from .model import TOOL_SITE, ArmPlantModel, build_model

__all__ = ["TOOL_SITE", "ArmPlantModel", "MujocoRun", "build_model", "run_mujoco"]


def __getattr__(name):
    # The loop needs the native extension; the model alone does not (its witness test
    # loads it without the extension).
    if name in ("run_mujoco", "MujocoRun"):
        from . import loop

        return getattr(loop, name)
    raise AttributeError(name)

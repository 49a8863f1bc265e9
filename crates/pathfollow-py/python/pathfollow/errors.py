"""The exceptions of pathfollow: each carries the library's message (file:line:column and
the key for a file, the segment for a path, the joint for a model), as the command line
prints it.

File, path, URDF and model problems are ValueErrors, so ``except ValueError`` catches
bad input; a file that does not exist raises the built-in FileNotFoundError.
"""


class PathfollowError(Exception):
    """Base class of the library's exceptions."""


class SpecError(PathfollowError, ValueError):
    """A scenario or path file, a built-in name or an option is invalid."""


class PathError(PathfollowError, ValueError):
    """A path cannot be built or evaluated (the waypoint or segment at fault)."""


class UrdfError(PathfollowError, ValueError):
    """A URDF cannot become a model (the joint or link at fault)."""


class ModelError(PathfollowError, ValueError):
    """A model evaluation failed (e.g. M(q) not positive definite)."""


class RunError(PathfollowError, RuntimeError):
    """A run failed, or its files could not be written."""


class StepError(PathfollowError, RuntimeError):
    """A control step gave no command (the model or the path failed)."""


class SingularConfiguration(StepError):
    """A singular configuration: the decoupling matrix lost rank (Remark 4.2.7).

    ``command`` holds the damped least-squares command (finite, within the limits):
    apply it to move out of the singular region, or stop.
    """

    command = None

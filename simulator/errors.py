"""Errors a user of the simulator can cause, each with a message that says what was wrong, where, and
what to do. Failures of a plan step are not errors: they are outcomes in the execution report."""


class SimulatorError(Exception):
    """Base of every error the simulator raises on bad input."""


class SemanticMapError(SimulatorError):
    """The environment (semantic map) cannot be read or lacks something the world needs."""


class RobotModelError(SimulatorError):
    """A URDF, an SRDL description or a groups file cannot be read or is not a usable robot."""


class PlanFormatError(SimulatorError):
    """A plan file or plan data cannot be read as a sequence of operator steps."""


class UnknownOperatorError(SimulatorError):
    """A plan uses an operator that no process module of the platform implements."""


class UnknownSymbolError(SimulatorError):
    """A plan step names a symbol (arm, region, object, pose) that the world or robot does not know."""


class OutputPathError(SimulatorError):
    """A file the command line is asked to write (a replay, an SRDL description) cannot be written there."""

"""Errors raised by the solver core."""


class CoreError(Exception):
    """Base of the core's errors."""


class SolverInstability(CoreError):
    """The run left its numerical bounds (NaN/Inf, runaway speed, energy ratio).

    Attributes: time_s, element (name), quantity, value.
    """

    def __init__(self, message, time_s=float("nan"), element="", quantity="", value=float("nan")):
        super().__init__(message)
        self.time_s = time_s
        self.element = element
        self.quantity = quantity
        self.value = value


class StepTooLarge(CoreError):
    """A requested time step exceeds the stable estimate (and was not forced)."""

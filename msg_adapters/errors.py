"""The one error class of msg_adapters."""


class AdapterError(ValueError):
    """A message that cannot become a command. `reason` is a short counter key."""

    def __init__(self, reason: str, message: str):
        super().__init__(f"{reason}: {message}")
        self.reason = reason

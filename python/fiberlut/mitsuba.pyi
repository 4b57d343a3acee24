from typing import Any

THETA_SIGN: float

def register(name: str = ...) -> Any:
    """Register the `fiberlut` BSDF in the current Mitsuba variant."""

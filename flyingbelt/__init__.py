"""flyingbelt: model, modes, input shaping and the device link for cable-suspended belts."""

import os

from flyingbelt.modes import ModalSet, Mode
from flyingbelt.params import BeltParams, load_belt


def quick() -> bool:
    """True when heavy runs should be shortened (``FLYINGBELT_QUICK=1``, set by the tests)."""
    return os.environ.get("FLYINGBELT_QUICK", "") == "1"


__all__ = ["BeltParams", "ModalSet", "Mode", "load_belt", "quick"]

"""The device link: the serial protocol, the pyserial client, the virtual board and a Python
model of the board."""

from flyingbelt.device.client import BeltClient, DeviceError, ForeignPortError, LinkError
from flyingbelt.device.compat import board_compatibility, warn_board_compatibility
from flyingbelt.device.protocol import ProtocolError

__all__ = ["BeltClient", "DeviceError", "ForeignPortError", "LinkError", "ProtocolError",
           "board_compatibility", "warn_board_compatibility"]

"""The device link: the serial protocol, the pyserial client and the virtual board."""

from flyingbelt.device.client import BeltClient, DeviceError
from flyingbelt.device.protocol import ProtocolError

__all__ = ["BeltClient", "DeviceError", "ProtocolError"]

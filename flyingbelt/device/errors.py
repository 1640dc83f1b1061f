"""What can go wrong on the link, as exceptions whose messages say which and why."""


class DeviceError(RuntimeError):
    """The board refused a command or did not answer; the message says which and why."""


class LinkError(DeviceError):
    """No (matching) reply: the link, not the board's judgement, failed."""


class HandshakeError(LinkError):
    """The port opened, but no HELLO reply came from it."""


class ForeignPortError(DeviceError):
    """The port now belongs to another program; nothing was written to it."""


class NotABoardError(ForeignPortError):
    """Something answered HELLO, but not a flyingbelt board."""

"""What the board says about itself in its HELLO reply."""

from __future__ import annotations

from dataclasses import dataclass

from flyingbelt.device.compat import BOARD_TICK_US
from flyingbelt.device.errors import NotABoardError
from flyingbelt.device.protocol import Reply
from flyingbelt.shaping.coeffs import FIRMWARE_MAX_TAPS


@dataclass(frozen=True)
class BoardInfo:
    """``OK HELLO 1 flyingbelt <fw> maxtaps=4096 line=200 chunk=16 tick_us=10000 classes=3
    follower=quantised``.

    ``tick_us`` is ``None`` for a firmware that does not report it (it ran a 10 ms tick);
    ``classes`` is 1 for one without a router (it runs one shaper); ``follower`` is
    ``"rounded"`` for one that does not report it (0.2.0 and before: the stage follows the
    whole-step reference only within the limits, ``firmware/core/follower.h``'s exact rule),
    ``"quantised"`` for one that also has the quantised rule."""

    protocol: int
    firmware: str
    maxtaps: int
    tick_us: int | None
    fields: tuple[str, ...]
    classes: int = 1
    follower: str = "rounded"

    @property
    def tick(self) -> int:
        """The board's tick [µs] (10 000 where the firmware does not say)."""
        return BOARD_TICK_US if self.tick_us is None else self.tick_us

    @property
    def quantised_follower(self) -> bool:
        """Whether the board follows a reference whose whole-step rounding exceeds the
        acceleration while the smooth one keeps it (firmware 0.3.0 on)."""
        return self.follower == "quantised"

    @classmethod
    def from_reply(cls, reply: Reply, port: str = "the port") -> BoardInfo:
        f = reply.fields
        if len(f) < 3 or f[1] != "flyingbelt":
            raise NotABoardError(f"{port} answered HELLO with {' '.join(f)!r}, "
                                 "not a flyingbelt board")
        kv = dict(x.split("=", 1) for x in f[3:] if "=" in x)
        try:
            maxtaps = int(kv.get("maxtaps", FIRMWARE_MAX_TAPS))
            tick_us = int(kv["tick_us"]) if "tick_us" in kv else None
            protocol = int(f[0])
            classes = int(kv.get("classes", 1))
        except ValueError:
            raise NotABoardError(f"{port}: malformed HELLO reply {' '.join(f)!r}") from None
        return cls(protocol, f[2], maxtaps, tick_us, tuple(f), classes,
                   kv.get("follower", "rounded"))

"""A strategy designed for the follower's quantised rule is refused, before anything is sent, by
a board whose HELLO does not say ``follower=quantised`` (firmware 0.2.0 and before), and
accepted by one that does (the virtual board runs the same core as the ESP32)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flyingbelt.app.installation import Installation
from flyingbelt.app.session import BoardError
from flyingbelt.device import BeltClient, DeviceError
from flyingbelt.device.fake import ContractBoard, line
from flyingbelt.device.follower_needs import needs_quantised_follower, quantised_classes
from flyingbelt.device.hello import BoardInfo
from flyingbelt.device.protocol import decode
from flyingbelt.device.strategies import build_strategy, default_strategy
from flyingbelt.device.strategy_upload import uploadable_problems
from flyingbelt.device.virtual import VirtualBoard
from flyingbelt.moves.strategy import MoveStrategy, single
from flyingbelt.shaping import Shaper, paper_modes
from flyingbelt.units import DEG

TS = 0.01
A_MAX = 720 * DEG
V_MAX = 180 * DEG
# at 720°/s², 10 ms and 10 000 steps/rev a_max·Ts² is 0.072° = 2 whole steps; the rounding
# moves the second difference by < 2 steps, so the rounded follower tracks (2 − 1)/2 of it
ROUNDED_SHARE = 0.5

NEW_HELLO = ("OK HELLO 1 flyingbelt 0.3.0 maxtaps=4096 line=200 chunk=16 tick_us=10000 "
             "classes=3 follower=quantised")
OLD_HELLO = "OK HELLO 1 flyingbelt 0.2.0 maxtaps=4096 line=200 chunk=16 tick_us=10000 classes=3"


class OldRouterBoard(ContractBoard):
    """Firmware 0.2.0: the router, but only the rounded follower (no ``follower=``)."""

    def reply(self, cmd: str, args: list[str]) -> bytes:
        if cmd == "HELLO":
            return line(OLD_HELLO)
        return super().reply(cmd, args)


def board(text: str) -> BoardInfo:
    return BoardInfo.from_reply(decode(line(text)))


def ramp(accel_share: float, move_rad: float = math.pi) -> Shaper:
    """Taps rising by δ a tap, flat, falling by δ: their steepest step (ends included) is
    δ = share·a_max·Ts²/D, so a move of D asks exactly share·a_max."""
    d = accel_share * A_MAX * TS**2 / move_rad
    rise = math.floor(math.sqrt(0.4 / d))  # the ramps hold < ½: the top fits within δ
    sides = d * np.arange(1, rise + 1)
    top_sum = 1.0 - 2 * sides.sum()
    flat = math.ceil(top_sum / ((rise + 1) * d))  # the top within δ of the last ramp tap
    top = top_sum / flat
    assert rise * d <= top <= (rise + 1) * d
    return Shaper(np.concatenate([sides, np.full(flat, top), sides[::-1]]), TS)


def test_hello_says_which_follower_and_a_board_that_does_not_has_the_rounded_one():
    new, old = board(NEW_HELLO), board(OLD_HELLO)
    assert (new.follower, new.quantised_follower) == ("quantised", True)
    assert (old.follower, old.quantised_follower) == ("rounded", False)
    assert (new.classes, new.tick, new.firmware) == (3, 10000, "0.3.0")  # the others still read
    unknown = board(OLD_HELLO + " follower=something_else")
    assert not unknown.quantised_follower


@pytest.mark.parametrize(("share", "needs"), [(0.6, True), (0.4, False), (0.98, True),
                                              (1.5, False)])
def test_a_ramp_needs_the_quantised_rule_between_the_rounded_share_and_the_limit(share, needs):
    # above a_max neither rule follows it (both boards fall back alike): not this check's concern
    strategy = single(ramp(share))
    assert needs_quantised_follower(strategy) is (ROUNDED_SHARE < share <= 1.0) is needs
    if needs:
        (d,) = quantised_classes(strategy)
        assert d.index == 0 and d.move_rad == pytest.approx(math.pi)
        assert d.accel == pytest.approx(share * A_MAX, rel=1e-9)
        assert d.rounded_max == pytest.approx(ROUNDED_SHARE * A_MAX, rel=1e-12)


def test_the_jumps_from_and_to_rest_count():
    # n equal taps: no change inside, a jump of 1/n at each end: π/(n·Ts²) = 0.625·a_max at 4000
    n = 4000
    assert math.pi / (n * TS**2) / A_MAX == pytest.approx(0.625)
    assert needs_quantised_follower(single(Shaper(np.full(n, 1 / n), TS)))
    assert not needs_quantised_follower(single(Shaper(np.full(2 * n, 1 / (2 * n)), TS)))


def test_a_class_is_judged_on_its_own_largest_move_with_the_boards_limits():
    # the same ramp as class 1 up to 60°: a third of the move asks a third of 0.9·a_max
    steep = ramp(0.9)
    gentle = ramp(0.3)
    assert not needs_quantised_follower(MoveStrategy((steep, gentle), (60 * DEG,)))
    (d,) = quantised_classes(MoveStrategy((gentle, steep), (60 * DEG,)))
    assert d.index == 1
    # at twice the acceleration a_max·Ts² is 4 steps: the rounded follower tracks 3/4 of it,
    # and the ramp asks 0.45 of it; at half (1 step) the rounding alone uses it all; at 40 000
    # steps/rev it is 8 steps, and the rounded follower tracks 7/8 of it
    assert needs_quantised_follower(single(steep))
    assert not needs_quantised_follower(single(steep), V_MAX, 2 * A_MAX)
    assert needs_quantised_follower(single(ramp(0.15)), V_MAX, A_MAX / 2)
    assert not needs_quantised_follower(single(ramp(0.15)))
    assert needs_quantised_follower(single(ramp(0.6)))
    assert not needs_quantised_follower(single(ramp(0.6)), V_MAX, A_MAX, steps_per_rev=40_000)


@pytest.fixture(scope="module")
def designed() -> dict[str, MoveStrategy]:
    modes = paper_modes()
    return {name: build_strategy(name, modes, TS)
            for name in ("h2", "move_aware_minimax", "move_aware_swift")}


def test_the_swift_and_gentle_classes_need_it_and_the_minimax_and_h2_do_not(designed):
    assert not needs_quantised_follower(designed["h2"])
    assert not needs_quantised_follower(designed["move_aware_minimax"])
    assert [d.index for d in quantised_classes(designed["move_aware_swift"])] == [1]
    # H2 up to the edge the stage follows exactly, and the gentle class
    assert [d.index for d in quantised_classes(default_strategy())] == [0, 1]


def test_an_old_board_refuses_the_swift_strategy_before_anything_is_sent(designed):
    fake = OldRouterBoard()
    belt = BeltClient("fake", opener=fake.opener).open()
    problems = uploadable_problems(designed["move_aware_swift"], belt.board)
    assert len(problems) == 1
    assert "class 2" in problems[0] and "firmware 0.2.0" in problems[0]
    assert "0.3.0 or later" in problems[0] and "move_aware_minimax" in problems[0]
    asks = quantised_classes(designed["move_aware_swift"])[0].accel / DEG
    assert f"{asks:.0f}°/s²" in problems[0] and "360°/s²" in problems[0]
    with pytest.raises(DeviceError, match="class 2 asks for up to"):
        belt.upload(designed["move_aware_swift"])
    assert not any(x.startswith((b"US", b"UB", b"UC")) for x in fake.lines)
    assert uploadable_problems(designed["move_aware_minimax"], belt.board) == []


def test_the_check_uses_the_limits_the_client_sent(designed):
    # the ramp at 0.6 of 720°/s² is 0.3 of 1440°/s², within what the rounded follower tracks
    # (and the swift class, 0.99 of 720°/s², is 0.495 of it)
    fake = OldRouterBoard()
    belt = BeltClient("fake", opener=fake.opener).open()
    shaper = ramp(0.6)
    with pytest.raises(DeviceError, match="the shaper asks for up to 432°/s²"):
        belt.upload(shaper)
    assert not any(x.startswith(b"UB") for x in fake.lines)
    belt.set_limits(-1000.0, 1000.0, 180.0, 1440.0)
    assert belt.upload(shaper)  # sent and verified against the fake's STATUS below
    assert any(x.startswith(b"UB") for x in fake.lines)
    with pytest.raises(DeviceError, match="the board refused 'US"):  # the fake has no US
        belt.upload(designed["move_aware_swift"])


@pytest.fixture(autouse=True)
def fake_status_matches(monkeypatch):
    """The fake's STATUS reports whatever shaper was last announced with UB."""
    original = ContractBoard.reply

    def reply(self, cmd, args):
        if cmd == "UB":
            self.status.update(taps=args[0], crc=args[1])
        return original(self, cmd, args)

    monkeypatch.setattr(ContractBoard, "reply", reply)


def test_the_installer_app_shows_the_refusal(tmp_path, designed):
    inst = Installation(tmp_path)
    fake = OldRouterBoard()
    inst.session.client = BeltClient("fake", opener=fake.opener).open()
    try:
        with pytest.raises(BoardError, match=r"upload: .*class 2 asks .* update the firmware"):
            inst.upload(designed["move_aware_swift"])
    finally:
        inst.close()
    assert not any(x.startswith((b"US", b"UC")) for x in fake.lines)


def test_the_virtual_board_says_quantised_and_takes_the_swift_strategy(designed):
    with VirtualBoard() as vb, BeltClient(vb.port) as belt:
        assert belt.board.quantised_follower
        assert belt.board.firmware == "0.3.0"
        swift = designed["move_aware_swift"]
        assert belt.upload(swift)
        st = belt.status()
    assert st["class_taps"] == ",".join(str(s.n) for s in swift.shapers)


def test_design_says_which_firmware_a_strategy_needs(tmp_path, capsys):
    from flyingbelt.cli import main

    omega = ["--omega", "2.58", "3.55", "--xi", "0.01"]
    swift = ["design", "--strategy", "move_aware_swift", *omega, "-o", str(tmp_path / "s.xml")]
    assert main(swift) == 0
    assert "needs firmware 0.3.0 or later" in capsys.readouterr().err
    assert main(["design", "--strategy", "h2", *omega, "-o", str(tmp_path / "h2.xml")]) == 0
    assert "needs firmware" not in capsys.readouterr().err

"""The move-aware strategy on the board: the virtual board streaming large and small moves, new
targets arriving mid-move, agrees with ``BoardModel`` to the step and with ``RouterStream`` (the
Python router) to the printed digit; a strategy upload is verified from STATUS, survives a
restart, and bad uploads are refused with a named error, the running set untouched."""

import numpy as np
import pytest
import serial

from flyingbelt.device import BeltClient, DeviceError
from flyingbelt.device.board_model import BoardModel
from flyingbelt.device.fake import ContractBoard, line
from flyingbelt.device.protocol import decode, encode
from flyingbelt.device.strategies import DEFAULT_STRATEGY, default_strategy
from flyingbelt.device.strategy_files import edges_steps
from flyingbelt.device.strategy_upload import expected_status, strategy_upload_lines
from flyingbelt.device.virtual import VirtualBoard
from flyingbelt.moves import MoveStrategy, RouterStream
from flyingbelt.shaping import Shaper
from flyingbelt.units import DEG

PRINTED = 6e-5  # the trace prints the shaped reference with 4 decimals


def random_shaper(n: int, seed: int) -> Shaper:
    taps = np.random.default_rng(seed).random(n) + 0.05
    return Shaper(taps / taps.sum(), 0.01, kind="random")


def three_classes() -> MoveStrategy:
    """Small, middle and large moves (≤ 20°, ≤ 90°, above), short random shapers."""
    return MoveStrategy((random_shaper(40, 1), random_shaper(90, 2), random_shaper(150, 3)),
                        (20 * DEG, 90 * DEG), "three")


def moves(n_frames: int, seed: int, drift_deg: float = 40.0) -> np.ndarray:
    """Targets [deg]: held for 0.1..3 s (often less than a shaper: new targets mid-move), each
    jump small (1..20°), middle (20..90°) or large (90..175°), mostly one way round."""
    rng = np.random.default_rng(seed)
    out, a = [], 0.0
    while len(out) < n_frames:
        size = [rng.uniform(1, 20), rng.uniform(20, 90), rng.uniform(90, 175)][rng.integers(3)]
        a += size * (1 if rng.random() < 0.5 + drift_deg / 200 else -1)
        out.extend([a] * int(rng.integers(10, 300)))
    wrapped = (np.asarray(out[:n_frames]) + 180.0) % 360.0 - 180.0  # as a tracker reports them
    return np.round(wrapped, 4)


def stream_on_board(vb: VirtualBoard, angles: np.ndarray, strategy=None) -> dict:
    with BeltClient(vb.port) as belt:
        if strategy is not None:
            belt.upload(strategy)
        belt.home()
        belt.stream(angles, paced=False, window=32)
        return belt.status()


def routed_reference(strategy: MoveStrategy, angles: np.ndarray):
    """The model frame by frame: its limiter outputs and its trace, for RouterStream."""
    model = BoardModel(strategy)
    limited, turns = [], []
    for a in angles:
        model.run([a])
        limited.append(model.limited_steps)
        turns.append(model.turns)
    return np.array(limited), np.array(turns)


def check_against_models(trace_path, angles, strategy, status):
    rows = np.genfromtxt(trace_path, delimiter=",", names=True)[-angles.size:]
    model = BoardModel(strategy)
    got = model.run(angles)
    assert np.array_equal(rows["turns"], got.turns)
    assert np.array_equal(rows["target_steps"], got.target)
    assert np.max(np.abs(rows["shaped_steps"] - got.shaped)) <= PRINTED
    assert np.array_equal(rows["motor_steps"], got.motor)
    assert (int(status["pos"]), int(status["target"]), int(status["turns"])) == \
        (model.position, model.target, model.turns)
    assert int(status["limited"]) == model.limited
    # RouterStream, the Python router, on the same limiter outputs, until the board first
    # re-bases a turn away or moves one between classes (both change the float32 rounding)
    limited, turns = routed_reference(strategy, angles)
    router = RouterStream(strategy.shapers, edges_steps(strategy))
    ref, before = [], np.cumsum(turns != 0) == 0
    for i, s in enumerate(limited[before]):
        ref.append(router.step(s))
        if np.max(np.abs(router.inputs[1:]), initial=0.0) >= model.rev:  # levelled after it
            before[i + 1:] = False
            break
    ref = np.array(ref[:before.sum()], dtype=np.float32)
    assert before.sum() > 1000
    assert np.max(np.abs(rows["shaped_steps"][before] - ref)) <= PRINTED
    assert np.array_equal(got.shaped[before], ref.astype(np.float64))
    return rows


def test_the_default_strategy_on_the_board_is_the_model_and_the_router(tmp_path):
    strategy = default_strategy()
    (edge,) = edges_steps(strategy)  # H2 up to ~24.5°: what the stage follows through it
    assert len(strategy.shapers) == 2 and 20 * DEG < edge / 10_000 * 360 * DEG < 30 * DEG
    assert strategy.name == DEFAULT_STRATEGY
    angles = moves(12_000, seed=3)
    trace = tmp_path / "trace.csv"
    with VirtualBoard(flash=tmp_path / "f.bin", lockstep=True, trace=trace) as vb:
        st = stream_on_board(vb, angles)
    assert st["store"] == "default"
    assert {k: st[k] for k in expected_status(strategy)} == expected_status(strategy)
    rows = check_against_models(trace, angles, strategy, st)
    jumps = np.abs(np.diff(rows["target_steps"]))
    assert np.sum(jumps > edge) > 10 and np.sum((jumps > 0) & (jumps <= edge)) > 10
    assert abs(rows["turns"][-1]) >= 2  # re-basing happened with both classes in use


def test_an_uploaded_three_class_strategy_is_verified_stored_and_run(tmp_path):
    strategy = three_classes()
    flash = tmp_path / "f.bin"
    with VirtualBoard(flash=flash, lockstep=True) as vb, BeltClient(vb.port) as belt:
        assert belt.board.classes == 3
        belt.upload(strategy)
    angles = moves(6000, seed=5)
    trace = tmp_path / "trace.csv"
    with VirtualBoard(flash=flash, lockstep=True, trace=trace) as vb:  # from flash
        st = stream_on_board(vb, angles)
    assert st["store"] == "flash" and st["classes"] == "3"
    assert st["edges"] == ",".join(str(e) for e in edges_steps(strategy))
    check_against_models(trace, angles, strategy, st)


def raw_send(ser, line: bytes):
    ser.write(line)
    return decode(ser.readline())


def test_bad_strategy_uploads_are_refused_by_name_and_change_nothing(tmp_path):
    strategy = three_classes()
    good = strategy_upload_lines(strategy)
    us = good[0].decode().split("*")[0].split()  # US K crc ts n1 n2 n3 e1 e2
    down = [*us[:7], us[8], us[7]]  # the edges swapped: not increasing
    big = [*us[:4], "4000", "90", "150", *us[7:]]
    bad_crc = [us[0], us[1], f"{int(us[2], 16) ^ 1:08x}", *us[3:]]
    with VirtualBoard(flash=tmp_path / "f.bin", lockstep=True) as vb:
        with BeltClient(vb.port) as belt:
            before = belt.status()
        with serial.Serial(vb.port, 115200, timeout=5) as ser:
            r = raw_send(ser, encode(*down))
            assert (r.ok, r.code, r.command) == (False, 5, "US")
            assert "edges must be increasing" in r.text
            r = raw_send(ser, encode(*big))
            assert (r.ok, r.code, r.command) == (False, 8, "US") and "exceed 4096" in r.text
            replies = [raw_send(ser, line) for line in [encode(*bad_crc), *good[1:]]]
            assert all(x.ok for x in replies[:-1])
            assert (replies[-1].code, replies[-1].command) == (7, "UE")
            replies = [raw_send(ser, line) for line in [*good[:5], good[-1]]]  # truncated
            assert (replies[-1].code, replies[-1].command) == (6, "UE")
        with BeltClient(vb.port) as belt:
            after = belt.status()
    keys = ("crc", "taps", "classes", "edges", "class_taps", "class_crc", "store")
    assert {k: after[k] for k in keys} == {k: before[k] for k in keys}


def test_a_board_without_a_router_is_told_so_before_anything_is_sent():
    board = ContractBoard()  # its HELLO has no classes=: firmware 0.2, one shaper
    belt = BeltClient("fake", opener=board.opener).open()
    with pytest.raises(DeviceError, match="runs one shaper, not a strategy of 3 classes"):
        belt.upload(three_classes())
    assert not any(line.startswith((b"US", b"UB", b"UC")) for line in board.lines)
    too_big = MoveStrategy((random_shaper(3000, 4), random_shaper(2000, 5)), (60 * DEG,))
    with pytest.raises(DeviceError, match="5000 taps in all"):
        BeltClient("fake", opener=ClassesBoard().opener).open().upload(too_big)


class ClassesBoard(ContractBoard):
    """A board that announces its router (classes=3)."""

    def reply(self, cmd: str, args: list[str]) -> bytes:
        if cmd == "HELLO":
            return line("OK HELLO 1 flyingbelt 0.3.0 maxtaps=4096 line=200 chunk=16 "
                        "tick_us=10000 classes=3")
        return super().reply(cmd, args)


def test_a_move_of_exactly_an_edge_goes_to_the_smaller_class():
    # class k takes edges[k-1] < |move| <= edges[k] (firmware/PROTOCOL.md): moves on each edge
    # and one step either side, each way round; the class is the one whose level changed
    strategy = three_classes()
    e0, e1 = edges_steps(strategy)
    step_deg = 360.0 / BoardModel(strategy).rev
    cases = [(e0, 0), (-e0, 0), (e0 + 1, 1), (e0 - 1, 0), (e1, 1), (-e1, 1), (e1 + 1, 2),
             (-(e1 + 1), 2), (e1 - 1, 1)]
    model, pos = BoardModel(strategy), 0
    for move, want in cases:
        pos += move
        before = model.levels.copy()
        model.run([round(pos * step_deg, 4)])
        changed = np.flatnonzero(model.levels != before)
        assert changed.tolist() == [want], (move, changed)
        assert model.levels[want] - before[want] == move and model.turns == 0

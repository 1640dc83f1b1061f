"""The board in Python (``BoardModel``: limiter from the stage's position, float32 FIR, follower,
re-basing of whole turns) against the virtual board, to the step, over many net turns; and the
planning rules it is made of, against their definitions."""

import math

import numpy as np
import pytest

from flyingbelt.device import BeltClient
from flyingbelt.device.board_model import BoardModel
from flyingbelt.device.strategies import default_strategy
from flyingbelt.device.virtual import VirtualBoard
from flyingbelt.planning import STEPS_PER_REV, follow_steps, limit_steps, rebase_turns
from flyingbelt.shaping import Shaper, default_shaper

REV = STEPS_PER_REV


@pytest.mark.parametrize("seed", range(3))
def test_limit_steps_goes_the_shortest_way_from_the_target_within_a_turn_of_the_stage(seed):
    rng = np.random.default_rng(seed)
    for _ in range(2000):
        deg = rng.uniform(-36000, 36000)
        p = float(rng.integers(-2 * REV, 2 * REV))
        q = p + rng.uniform(-1.6, 1.6) * REV  # the previous target, up to 1.6 turns away
        s = limit_steps(deg, q, p)
        raw = deg * REV / 360.0
        turns = (s - raw) / REV
        assert abs(turns - round(turns)) < 1e-9  # the same angle
        nearest_q = raw + round((q - raw) / REV) * REV  # independent: the nearest to q
        if abs(nearest_q - p) <= REV - 1e-6:
            assert s == pytest.approx(nearest_q)     # continues the way round from q
        elif abs(nearest_q - p) > REV + 1e-6:
            assert abs(s - p) <= REV / 2 + 1e-9      # else the shortest way from the stage
        assert abs(s - p) <= REV + 1e-9              # never more than a turn from the stage


def test_limit_steps_keeps_the_range_and_goes_the_other_way_round():
    lo, hi = -0.25 * REV, 0.25 * REV  # ±90°
    assert limit_steps(-170.0, 0.45 * REV, 0.45 * REV, lo, hi) == hi  # nearest +190°: clamped
    assert limit_steps(80.0, -0.2 * REV, -0.2 * REV, lo, hi) == pytest.approx(80 / 360 * REV)


@pytest.mark.parametrize("p", [0, 1, REV - 1, REV, REV + 1, 3 * REV + 17, -1, -REV, -REV - 5,
                               -7 * REV + 3, 2**31 - 1, -(2**31)])
def test_rebase_turns_truncates_toward_zero_and_only_beyond_one_turn(p):
    k = rebase_turns(p)
    assert k == int(p / REV) if abs(p) >= REV else k == 0
    assert abs(p - k * REV) < REV and (p - k * REV) * p >= 0
    assert rebase_turns(p, REV, False) == 0  # a limited range is never re-based


def circling_visitors(n_frames: int, seed: int = 0) -> np.ndarray:
    """Targets [deg]: people circling the belt (mostly one way round: net turns), stops,
    ±180° jumps, and bursts of glitched frames (which push the follower off its tracking)."""
    rng = np.random.default_rng(seed)
    out, a = [], 0.0
    while len(out) < n_frames:
        kind = rng.choice(3, p=[0.6, 0.2, 0.2])
        n = int(rng.integers(100, 1500))
        if kind == 0:  # walking round at 20-70°/s (a child running: 140°/s), mostly one way
            speed = rng.uniform(20, 70) if rng.random() < 0.8 else rng.uniform(100, 140)
            rate = speed * rng.choice([-1, 1], p=[0.15, 0.85]) * 0.01
            seg = a + rate * np.arange(1, n + 1) + rng.normal(0, 0.3, n)
        elif kind == 1:  # standing still, tracking noise
            seg = a + rng.normal(0, 0.5, n)
        else:  # someone else, across the room: a jump of about ±180°
            seg = np.full(n, a + rng.choice([-1, 1]) * rng.uniform(150, 180))
        a = float(seg[-1])
        for i in rng.integers(0, n, n // 400):  # bursts of glitched frames from the tracker
            seg[i:i + 4] += rng.uniform(-45, 45)
        out.extend(seg)
    return np.asarray(out[:n_frames])


def contract_board(belt: BeltClient) -> bool:
    return belt.board is not None and belt.board.tick_us is not None


def test_the_model_agrees_with_the_virtual_board_to_the_step_over_many_turns(tmp_path):
    n = 40_000  # 400 simulated seconds
    angles = circling_visitors(n, seed=4)
    trace = tmp_path / "trace.csv"
    with VirtualBoard(flash=tmp_path / "f.bin", lockstep=True, trace=trace) as vb, \
            BeltClient(vb.port) as belt:
        if not contract_board(belt):
            pytest.skip("this firmware does not re-base turns yet (no tick_us= in HELLO)")
        belt.home()
        assert belt.stream(angles, paced=False, window=32) == n
        st = belt.status()
    model = BoardModel(default_strategy())  # what the board runs when nothing is stored
    got = model.run(angles)
    rows = np.genfromtxt(trace, delimiter=",", names=True)[-n:]
    assert abs(got.turns[-1]) >= 10  # the run really winds up turns
    assert np.array_equal(rows["turns"], got.turns)
    assert np.array_equal(rows["target_steps"], got.target)
    assert np.max(np.abs(rows["shaped_steps"] - got.shaped)) <= 6e-5  # printed with 4 decimals
    assert np.array_equal(rows["motor_steps"], got.motor)
    assert (int(st["pos"]), int(st["target"]), int(st["turns"])) == \
        (model.position, model.target, model.turns)
    assert int(st["limited"]) == model.limited


def test_after_many_turns_the_stage_settles_on_the_target_within_a_step():
    model = BoardModel(default_shaper())
    rate = 30.0 * 0.01  # circling at 30°/s for three simulated hours: 900 turns
    n = 3 * 3600 * 100
    angles = (rate * np.arange(1, n + 1)) % 360.0 - 180.0  # as a tracker reports them
    model.run(angles)
    last = angles[-1]
    settle = model.run(np.full(1000, last))  # the shaper's 4.7 s, and more
    assert model.turns >= 895
    target = settle.target[-1]
    assert abs(settle.motor[-1] - target) < 1
    assert abs(model.unwrapped_position - target) < 1
    # and the target is the visitor's angle
    assert math.remainder(target * 360 / REV - last, 360.0) == pytest.approx(0, abs=0.04)


def test_running_in_chunks_is_running_frame_by_frame():
    # the model carries its state (float64 position, float32 speed, FIR history) across calls
    # exactly: a soak runs it chunk by chunk, the board frame by frame
    angles = circling_visitors(3000, seed=7)
    whole, single = BoardModel(default_shaper()), BoardModel(default_shaper())
    got = whole.run(angles)
    motor = [single.run(angles[i:i + 1]).motor[0] for i in range(angles.size)]
    assert np.array_equal(got.motor, motor)
    assert np.array_equal(whole._f, single._f, equal_nan=True)  # NaN: no last target
    assert np.array_equal(whole._i, single._i)
    assert np.array_equal(whole.ring, single.ring)


def full_acceleration_shaper() -> Shaper:
    """A trapezoid of taps: a 100° move (2777.8 steps) speeds up at 0.99·720°/s² for 20 ticks,
    cruises and slows down at the same rate; its samples, rounded, accelerate beyond the limit."""
    n, m = 20, 50
    up = np.arange(1.0, n + 1)
    taps = np.concatenate([up, np.full(m, float(n)), up[-2::-1]])
    return Shaper(taps / taps.sum(), 0.01)


def test_a_shaper_at_the_full_acceleration_is_tracked_to_the_step_on_board_and_model(tmp_path):
    # 100° moves, five turns re-based on the way: the board and the model agree to the step,
    # neither falls back, and the old rule (without the unrounded shaped output) would have
    shaper = full_acceleration_shaper()
    angles = np.repeat(7.0 + 100.0 * np.arange(19), 200)
    trace = tmp_path / "trace.csv"
    with VirtualBoard(flash=tmp_path / "f.bin", lockstep=True, trace=trace) as vb, \
            BeltClient(vb.port) as belt:
        if not contract_board(belt):
            pytest.skip("this firmware does not re-base turns yet (no tick_us= in HELLO)")
        belt.upload(shaper)
        belt.home()
        assert belt.stream(angles, paced=False, window=32) == angles.size
        st = belt.status()
    model = BoardModel(shaper)
    got = model.run(angles)
    rows = np.genfromtxt(trace, delimiter=",", names=True)[-angles.size:]
    assert got.turns[-1] == 5 and np.array_equal(rows["turns"], got.turns)
    assert np.array_equal(rows["motor_steps"], got.motor)
    assert int(st["limited"]) == model.limited == 0
    r = np.sign(got.shaped) * np.floor(np.abs(got.shaped) + 0.5)
    assert np.max(np.abs(np.diff(r, 2))) >= 3  # the rounding accelerates beyond 2 steps/tick²
    np.testing.assert_array_equal(got.motor, r)  # on the rounded reference at each tick's end
    rest = np.sign(got.target) * np.floor(np.abs(got.target) + 0.5)
    assert follow_steps(r, rest, 5000.0, 20000.0)[1] > 0

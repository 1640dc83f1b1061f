"""The whole twin in one call: crowd → frames → vision → 100 Hz targets → firmware → belt →
metrics, per strategy."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from tqdm.auto import tqdm

from flyingbelt.model.linear import linearize
from flyingbelt.model.simulate import SimResult
from flyingbelt.params import BeltParams, load_belt
from flyingbelt.twin import scene
from flyingbelt.twin.belt import simulate_belt
from flyingbelt.twin.crowd import CrowdTracks, Room, simulate_crowd
from flyingbelt.twin.firmware import BOARDS, run_board, stage_angle
from flyingbelt.twin.metrics import TwinMetrics, measure
from flyingbelt.twin.perception import observe, track_errors
from flyingbelt.twin.strategies import DEFAULT, build, check_names
from flyingbelt.twin.targets import followed_truth, held_targets, ticks
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.pipeline import FrameRecord


@dataclass(frozen=True)
class TwinConfig:
    duration_s: float = 60.0
    strategies: tuple[str, ...] = DEFAULT
    seed: int = 0
    board: str = "model"
    fps: float = 10.0  # the camera's frame rate
    vision_delay_s: float = 0.1  # a frame's transfer and processing
    camera: FisheyeCamera = field(default=scene.DEFAULT_CAMERA)
    room: Room = field(default=Room())

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration_s) and self.duration_s > 0):
            raise ValueError(f"duration must be > 0 s, got {self.duration_s}")
        if not (math.isfinite(self.fps) and 0 < self.fps <= 100):
            raise ValueError(f"fps must be in (0, 100], got {self.fps}")
        if self.board not in BOARDS:
            raise ValueError(f"unknown board {self.board!r}: choose from {', '.join(BOARDS)}")
        object.__setattr__(self, "strategies", check_names(self.strategies))


@dataclass
class StrategyRun:
    name: str
    stage_rad: np.ndarray  # α at each tick's end
    sim: SimResult
    metrics: TwinMetrics
    sim_wall_s: float
    firmware: str  # what ran the board


@dataclass
class TwinResult:
    config: TwinConfig
    crowd: CrowdTracks
    records: list[FrameRecord]
    t: np.ndarray  # the ticks [s]
    targets_rad: np.ndarray  # sent at each tick (wrapped)
    bearing_rad: np.ndarray  # the ground truth's followed visitor (NaN: nobody)
    followed: np.ndarray  # their id (−1: nobody)
    vision_error_m: np.ndarray  # every track in every frame vs the nearest true visitor
    runs: dict[str, StrategyRun]
    camera: FisheyeCamera  # with the room as its region

    @property
    def realtime_ratio(self) -> float:
        """Scene time over the belt model's wall time, for the slowest strategy."""
        return self.config.duration_s / max(r.sim_wall_s for r in self.runs.values())


def perceive(cfg: TwinConfig, progress: bool = True):
    """The crowd, the vision's records and the ground truth on the ticks."""
    crowd = simulate_crowd(cfg.duration_s, room=cfg.room, seed=cfg.seed)
    camera = scene.camera_for(cfg.room, cfg.camera)
    n_frames = int(cfg.duration_s * cfg.fps)
    frames = tqdm(scene.frames(crowd, cfg.duration_s, cfg.fps, camera, cfg.seed),
                  total=n_frames, desc="vision", unit="frame", disable=not progress)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        records = observe(frames, camera, cfg.fps)
    t = ticks(cfg.duration_s)
    bearing, who, _ = followed_truth(crowd, t, camera)
    return crowd, records, t, bearing, who, camera


def run_twin(cfg: TwinConfig = TwinConfig(), params: BeltParams | None = None,
             progress: bool = True) -> TwinResult:
    params = params or load_belt()
    crowd, records, t, bearing, who, camera = perceive(cfg, progress)
    targets = held_targets(records, t, cfg.vision_delay_s)
    modes = linearize(params).modal_set()
    runs = {}
    for name in tqdm(cfg.strategies, desc="strategies", disable=not progress):
        strategy = build(name, modes)
        motor, what = run_board(strategy, targets, cfg.board)
        alpha = stage_angle(motor)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a slack cable is reported by the metrics
            res, wall = simulate_belt(params, alpha)
        runs[name] = StrategyRun(name, alpha, res, measure(name, res, bearing, who), wall, what)
    return TwinResult(cfg, crowd, records, t, targets, bearing, who,
                      track_errors(records, crowd, camera), runs, camera)

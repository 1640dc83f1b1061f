"""The whole twin in one call: crowd → frames → vision → 100 Hz targets → firmware → belt →
metrics, per strategy."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from tqdm.auto import tqdm

from flyingbelt.fleet.installation import Belt
from flyingbelt.model.linear import linearize
from flyingbelt.model.simulate import SimResult
from flyingbelt.moves.deflection import participations
from flyingbelt.params import BeltParams, load_belt
from flyingbelt.twin import scene
from flyingbelt.twin.belt import simulate_belt
from flyingbelt.twin.crowd import CrowdTracks, Room, default_plans, simulate_crowd
from flyingbelt.twin.firmware import BOARDS, run_board, stage_angle
from flyingbelt.twin.metrics import TwinMetrics, measure
from flyingbelt.twin.perception import observe, track_errors
from flyingbelt.twin.strategies import DEFAULT, build, check_names
from flyingbelt.twin.targets import belt_targets, followed_truth, ticks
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
        self.room.check(default_plans())


@dataclass
class StrategyRun:
    name: str  # the strategy (and "@ belt" when the room has several)
    belt: Belt
    stage_rad: np.ndarray  # α at each tick's end
    sim: SimResult
    metrics: TwinMetrics
    sim_wall_s: float
    firmware: str  # what ran the board
    targets_rad: np.ndarray  # sent to this belt at each tick (wrapped)
    bearing_rad: np.ndarray  # the ground truth's visitor nearest this belt (NaN: nobody)
    followed: np.ndarray  # their id (−1: nobody)


@dataclass
class TwinResult:
    config: TwinConfig
    crowd: CrowdTracks
    records: list[FrameRecord]
    t: np.ndarray  # the ticks [s]
    belts: list[Belt]
    vision_error_m: np.ndarray  # every track in every frame vs the nearest true visitor
    runs: dict[str, StrategyRun]
    camera: FisheyeCamera  # with the room as its region

    @property
    def first(self) -> list[StrategyRun]:
        """The runs of the first belt (the one under the camera, by default the only one)."""
        return [r for r in self.runs.values() if r.belt == self.belts[0]]

    @property
    def targets_rad(self) -> np.ndarray:
        return self.first[0].targets_rad

    @property
    def bearing_rad(self) -> np.ndarray:
        return self.first[0].bearing_rad

    @property
    def followed(self) -> np.ndarray:
        return self.first[0].followed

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


def belts_of(cfg: TwinConfig) -> list[Belt]:
    """The room's belts, b1, b2, ..., their home along the camera's."""
    return [Belt(f"b{k + 1}", x, y, cfg.camera.home_rad)
            for k, (x, y) in enumerate(cfg.room.belts)]


def drive(params: BeltParams, strategy, targets_rad: np.ndarray, board: str = "model"
          ) -> tuple[np.ndarray, SimResult, float, str]:
    """One belt through the firmware: the stage α at each tick, the belt's response, the belt
    model's wall time [s] and what ran the board."""
    motor, what = run_board(strategy, targets_rad, board)
    alpha = stage_angle(motor)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a slack cable is reported by the metrics
        res, wall = simulate_belt(params, alpha)
    return alpha, res, wall, what


def run_twin(cfg: TwinConfig = TwinConfig(), params: BeltParams | None = None,
             progress: bool = True) -> TwinResult:
    params = params or load_belt()
    crowd, records, t, _, _, camera = perceive(cfg, progress)
    belts = belts_of(cfg)
    targets = belt_targets(records, camera, belts, t, cfg.vision_delay_s)
    lin = linearize(params)
    modes = lin.modal_set()
    weights = participations(lin, modes)
    runs = {}
    jobs = [(name, b) for name in cfg.strategies for b in belts]
    built = {}
    for name, belt in tqdm(jobs, desc="belts x strategies", disable=not progress):
        if name not in built:
            built[name] = build(name, modes, weights=weights)
        strategy = built[name]
        bearing, who, _ = followed_truth(crowd, t, camera, (belt.x_m, belt.y_m))
        alpha, res, wall, what = drive(params, strategy, targets[belt.id], cfg.board)
        label = name if len(belts) == 1 else f"{name} @ {belt.id}"
        runs[label] = StrategyRun(label, belt, alpha, res, measure(label, res, bearing, who),
                                  wall, what, targets[belt.id], bearing, who)
    return TwinResult(cfg, crowd, records, t, belts, track_errors(records, crowd, camera),
                      runs, camera)

"""The crowd: visitors moved by JuPedSim (collision-free speed model) in a room whose belts are
obstacles, so that people keep apart and walk round the belts as real visitors do.

Floor frame: metres, x along the home direction of the belt under the camera, y 90°
counter-clockwise from it (``vision.geometry``). Each visitor has a plan: where they enter,
when, the waypoints they walk to (the router of JuPedSim finds the way round the belts), how
long they stop at each, and the exit. A stop sets the agent's desired speed to 0 once it has
reached the waypoint; the others still avoid it. Deterministic for a seed (the seed draws the
walking speeds and a few centimetres of jitter on the waypoints).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import jupedsim as jps
import numpy as np
from shapely import Point, Polygon

DT_S = 0.01  # JuPedSim's recommended step
RECORD_EVERY = 5  # positions recorded every 50 ms
BELT_KEEP_OUT_M = 0.6  # the belt hangs at waist height: nobody walks within this of its axis


@dataclass(frozen=True)
class Plan:
    """One visitor: enters at ``start`` at ``t_enter``, walks through ``waypoints``
    (x, y, stop [s]) in order, then to ``exit`` (x, y)."""

    pid: int
    t_enter: float
    start: tuple[float, float]
    waypoints: tuple[tuple[float, float, float], ...]
    exit: tuple[float, float]
    radius_m: float = 0.22


@dataclass(frozen=True)
class Room:
    """A rectangular room [−half_x, half_x] × [−half_y, half_y] with belts (x, y) as holes."""

    half_x: float = 4.0
    half_y: float = 3.0
    belts: tuple[tuple[float, float], ...] = ((0.0, 0.0),)
    keep_out_m: float = BELT_KEEP_OUT_M

    def check(self, plans: list[Plan]) -> None:
        """A clear error for a belt outside the room or overlapping another, and for a plan
        that starts, stops or leaves where nobody can stand."""
        hx, hy, r = self.half_x, self.half_y, self.keep_out_m
        for k, (x, y) in enumerate(self.belts):
            if not (abs(x) <= hx - r and abs(y) <= hy - r):
                raise ValueError(f"belt {k + 1} at ({x:g}, {y:g}) m is not inside the "
                                 f"{2 * hx:g} × {2 * hy:g} m room")
        for (k, a), (j, b) in itertools.combinations(enumerate(self.belts), 2):
            if math.dist(a, b) < 2 * r:
                raise ValueError(f"belts {k + 1} and {j + 1} are {math.dist(a, b):.2f} m "
                                 f"apart: they need at least {2 * r:g} m")
        for p in plans:
            for x, y in (p.start, *((w[0], w[1]) for w in p.waypoints), p.exit):
                if not (abs(x) < hx and abs(y) < hy):
                    raise ValueError(f"visitor {p.pid}: ({x:g}, {y:g}) m is outside the room")
                near = [k + 1 for k, b in enumerate(self.belts)
                        if math.dist(b, (x, y)) < r + p.radius_m]
                if near:
                    raise ValueError(f"visitor {p.pid}: ({x:g}, {y:g}) m is inside belt "
                                     f"{near[0]}'s keep-out circle")

    def polygon(self) -> Polygon:
        hx, hy = self.half_x, self.half_y
        holes = [Point(b).buffer(self.keep_out_m, quad_segs=8).exterior.coords
                 for b in self.belts]
        return Polygon([(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)], holes)


def default_plans() -> list[Plan]:
    """Three seconds of empty floor (the camera learns its background), then: a visitor who
    comes to the belt and stops 12 s; one crossing the room past them; a third who stops on the
    belt's right for 15 s; a newcomer on the far side who comes closer than the third and stops
    (the belt turns round to face them); a last one walking along the back wall."""
    return [
        Plan(1, 3.0, (-3.7, -1.5), ((-1.3, -0.8, 12.0), (2.0, -2.2, 0.0)), (3.9, -2.0)),
        Plan(2, 6.0, (3.7, 1.4), ((0.3, 1.4, 0.0), (-2.5, 0.6, 0.0)), (-3.9, 0.2)),
        Plan(3, 17.0, (3.7, -2.6), ((1.2, -1.1, 15.0), (3.0, 0.5, 0.0)), (3.9, 1.2)),
        Plan(4, 27.0, (-3.7, 2.6), ((-0.8, 0.75, 10.0), (-2.0, 2.4, 0.0)), (-3.9, 2.6)),
        Plan(5, 42.0, (3.7, 2.6), ((0.0, 2.5, 0.0), (-2.5, 2.3, 0.0)), (-3.9, 2.0)),
    ]


@dataclass
class CrowdTracks:
    """What the crowd did: per visitor, the times and floor positions recorded (every 50 ms
    while present), and the radius."""

    times: dict[int, np.ndarray] = field(default_factory=dict)
    xy: dict[int, np.ndarray] = field(default_factory=dict)
    radius: dict[int, float] = field(default_factory=dict)

    def position(self, pid: int, t: float) -> tuple[float, float] | None:
        """Linear interpolation between records; None when the visitor is not there."""
        ts = self.times[pid]
        if ts.size == 0 or not ts[0] <= t <= ts[-1]:
            return None
        return (float(np.interp(t, ts, self.xy[pid][:, 0])),
                float(np.interp(t, ts, self.xy[pid][:, 1])))

    def present(self, t: float) -> list[tuple[int, float, float]]:
        """(id, x, y) of everyone in the room at ``t``."""
        return [(pid, *p) for pid in self.times if (p := self.position(pid, t)) is not None]


class _Walker:
    """A recorded visitor as ``vision.synthetic.SceneRenderer`` wants one."""

    def __init__(self, tracks: CrowdTracks, pid: int) -> None:
        self.tracks, self.pid, self.radius_m = tracks, pid, tracks.radius[pid]

    def position(self, t: float) -> tuple[float, float] | None:
        return self.tracks.position(self.pid, t)


def walkers(tracks: CrowdTracks) -> list[_Walker]:
    return [_Walker(tracks, pid) for pid in tracks.times]


def _journey(sim: jps.Simulation, plan: Plan, jitter: np.ndarray) -> tuple[int, list[int]]:
    stages = [sim.add_waypoint_stage((x + jx, y + jy), 0.25)
              for (x, y, _), (jx, jy) in zip(plan.waypoints, jitter, strict=True)]
    ex, ey = plan.exit
    stages.append(sim.add_exit_stage(Point(ex, ey).buffer(0.3, quad_segs=4).exterior.coords))
    journey = jps.JourneyDescription(stages)
    for a, b in itertools.pairwise(stages):
        journey.set_transition_for_stage(a, jps.Transition.create_fixed_transition(b))
    return sim.add_journey(journey), stages


def simulate_crowd(duration_s: float, plans: list[Plan] | None = None, room: Room | None = None,
                   seed: int = 0) -> CrowdTracks:
    """Run JuPedSim for ``duration_s``; visitors enter at their times (later if their door is
    taken), stop at their waypoints and leave through their exits."""
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"duration must be > 0 s, got {duration_s}")
    plans = default_plans() if plans is None else plans
    room = room or Room()
    room.check(plans)
    rng = np.random.default_rng(seed)
    sim = jps.Simulation(model=jps.CollisionFreeSpeedModel(), geometry=room.polygon(), dt=DT_S)
    pending = sorted(plans, key=lambda p: p.t_enter)
    speeds = {p.pid: float(rng.uniform(0.9, 1.3)) for p in pending}
    jitters = {p.pid: rng.uniform(-0.05, 0.05, (len(p.waypoints), 2)) for p in pending}
    tracks = CrowdTracks()
    agents: dict[int, int] = {}  # agent id → pid
    stops: dict[int, list[tuple[int, float]]] = {}  # pid → [(stage id, stop s)]
    resume: dict[int, float] = {}  # agent id → when it walks on
    stage_of: dict[int, int] = {}
    journeys: dict[int, tuple[int, list[int]]] = {}
    log: dict[int, list[tuple[float, float, float]]] = {p.pid: [] for p in pending}
    for k in range(round(duration_s / DT_S) + 1):
        t = k * DT_S
        while pending and pending[0].t_enter <= t:
            p = pending[0]
            if p.pid not in journeys:
                journeys[p.pid] = _journey(sim, p, jitters[p.pid])
            jid, stages = journeys[p.pid]
            try:
                aid = sim.add_agent(jps.CollisionFreeSpeedModelAgentParameters(
                    journey_id=jid, stage_id=stages[0], position=p.start,
                    desired_speed=speeds[p.pid], radius=p.radius_m))
            except RuntimeError:  # somebody stands in the door: try again next step
                break
            pending.pop(0)
            agents[aid], stage_of[aid] = p.pid, stages[0]
            stops[p.pid] = [(s, w[2]) for s, w in zip(stages, p.waypoints, strict=False)]
            tracks.radius[p.pid] = p.radius_m
        for agent in sim.agents():
            pid = agents[agent.id]
            if agent.stage_id != stage_of[agent.id]:  # reached a waypoint
                stop = dict(stops[pid]).get(stage_of[agent.id], 0.0)
                if stop > 0:
                    agent.model.desired_speed = 0.0
                    resume[agent.id] = t + stop
                stage_of[agent.id] = agent.stage_id
            if agent.id in resume and t >= resume[agent.id]:
                agent.model.desired_speed = speeds[pid]
                del resume[agent.id]
            if k % RECORD_EVERY == 0:
                log[pid].append((t, *agent.position))
        sim.iterate()
    for pid, rows in log.items():
        a = np.array(rows, dtype=float).reshape(-1, 3)
        tracks.times[pid], tracks.xy[pid] = a[:, 0], a[:, 1:]
        tracks.radius.setdefault(pid, 0.22)
    return tracks

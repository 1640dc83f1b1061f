"""Break the code on purpose, one change at a time, and see which tests notice.

Not a test module (pytest collects only ``test_*.py``) and not run in CI. Each mutation is a
list of exact text replacements; the script copies the repository to a temporary directory
(never touching the working tree), applies one mutation there, runs the chosen test files on
the copy (``PYTHONPATH=<copy>``, each file with ``pytest -x -q``; for a firmware mutation it
rebuilds the host build and runs ctest first), restores the file, and goes on. It prints

    | mutation | area | caught? | by which tests |

where "caught?" is ``yes``, ``NO`` (nothing failed: a gap), ``stale`` (the text to replace is
not in the code any more: the code changed; update the mutation) or ``build fails``.

    .venv/bin/python tests/mutations.py                 # every mutation, its chosen tests
    .venv/bin/python tests/mutations.py --python-only   # skip the firmware (C++) ones
    .venv/bin/python tests/mutations.py --only follower --only home
    .venv/bin/python tests/mutations.py --all           # also the whole pytest suite each time
    .venv/bin/python tests/mutations.py --no-x          # every catching test, not the first
    .venv/bin/python tests/mutations.py --list          # the mutations and whether they apply

A file may be a glob (``firmware/core/*.cpp``): the old text must occur exactly once in
exactly one of the matching files, so a mutation survives code moving between files.
"""

from __future__ import annotations

import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
IGNORE = shutil.ignore_patterns(".git", ".venv", "build", "out", "__pycache__", ".pytest_cache",
                                "*.egg-info", ".ipynb_checkpoints", ".hypothesis")
CORE = "firmware/core/*.cpp"


@dataclass(frozen=True)
class Mutation:
    name: str
    area: str
    edits: tuple[tuple[str, str, str], ...]  # (file or glob, exact old text, new text)
    tests: tuple[str, ...]  # test files (under tests/) run on the mutated copy
    description: str

    @property
    def firmware(self) -> bool:
        return any(f.endswith((".cpp", ".h")) for f, _, _ in self.edits)


def m(name, area, file, old, new, tests, description):
    return Mutation(name, area, ((file, old, new),), tuple(tests), description)


DEVICE = ("test_device_link.py", "test_device_client.py", "test_device_sessions.py",
          "test_device_resync.py")
MUTATIONS: list[Mutation] = [
    # -- model -------------------------------------------------------------------------------
    m("swing-labels-swapped", "model", "flyingbelt/model/linear.py",
      'name = "swing along buckle" if along >= across else "swing across buckle"',
      'name = "swing across buckle" if along >= across else "swing along buckle"',
      ["test_mode_labels.py", "test_cli_modes.py", "test_modes_closed_forms.py"],
      'the "along"/"across buckle" labels of the two swing modes swapped'),
    m("swing-labels-ignore-yaw", "model", "flyingbelt/model/linear.py",
      "    yaw = eq.q[3]\n", "    yaw = 0.0\n",
      ["test_mode_labels.py", "test_modes_closed_forms.py"],
      "swing labels from the X axis instead of the buckle's direction"),
    m("stiffness-2pct-high", "model", "flyingbelt/model/linear.py",
      "    K_r = (K_r + K_r.T) / 2\n", "    K_r = (K_r + K_r.T) / 2 * 1.02\n",
      ["test_modes_closed_forms.py", "test_cli_modes.py"],
      "the linear model's stiffness 2 % high (frequencies +1 %)"),
    m("modal-damping-halved", "model", "flyingbelt/model/linear.py",
      "zeta = float(phi[:, k] @ D_r @ phi[:, k] / (2 * omega[k]))",
      "zeta = float(phi[:, k] @ D_r @ phi[:, k] / (4 * omega[k]))",
      ["test_simulation_invariants.py", "test_modes_closed_forms.py"],
      "the linear model reports half the modal damping"),
    m("torsion-drag-halved", "model", "flyingbelt/model/numeric.py",
      "return cls(2 * xi * params.m2_kg * w_swing, 2 * xi * j_o2 * w_torsion)",
      "return cls(2 * xi * params.m2_kg * w_swing, xi * j_o2 * w_torsion)",
      ["test_simulation_invariants.py"],
      "Damping.modal gives half the torsion drag it claims"),
    # (the sign of the s·∂r33 term of ϑ2's row would be nearly equivalent: s·∂r33 ~ s²)
    m("tilt-output-sign", "model", "flyingbelt/model/linear.py",
      "ds = (r13 * J[2] + r23 * J[3]) / s", "ds = (r13 * J[2] - r23 * J[3]) / s",
      ["test_modes_closed_forms.py", "test_simulation_invariants.py"],
      "the linear output row of the nutation ϑ2 has a wrong sign"),
    # -- shaping -----------------------------------------------------------------------------
    m("n-min-search-one-long", "shaping", "flyingbelt/shaping/lp.py",
      "        best, end = h, length_of(h)\n    return end, best[:end]\n\n\ndef coarse_to_fine",
      "        best, end = h, length_of(h)\n    return end + 1, np.append(best[:end], 0.0)\n"
      "\n\ndef coarse_to_fine",
      ["test_time_optimal_length.py", "test_shaper_closed_forms.py"],
      "the n_min search ends one tap too long (its proof loop stops early)"),
    m("n-min-proof-skipped", "shaping", "flyingbelt/shaping/lp.py",
      "    end = length_of(best)\n    while end > 1:  # prove that one tap fewer is infeasible\n",
      "    end = length_of(best)\n    while False:  # prove that one tap fewer is infeasible\n",
      ["test_time_optimal_length.py", "test_shaper_closed_forms.py",
       "test_shaper_speed_search.py"],
      "the n_min search takes the first vertex's length without proving n_min − 1 infeasible"),
    m("lower-bound-too-high", "shaping", "flyingbelt/shaping/synthesis.py",
      "need = max((m.order + 1) * math.pi / (m.omega * math.sqrt(1 - m.xi**2)) for m in modes)",
      "need = max((m.order + 1.2) * math.pi / (m.omega * math.sqrt(1 - m.xi**2)) for m in modes)",
      ["test_time_optimal_length.py", "test_shaper_closed_forms.py"],
      "the 'provable' lower bound on n is 10 % too high"),
    m("sigma-undamped-frequency", "shaping", "flyingbelt/shaping/conditions.py",
      "    return complex(xi * mode_omega, mode_omega * np.sqrt(1.0 - xi * xi))\n",
      "    return complex(xi * mode_omega, mode_omega)\n",
      ["test_shaper_properties.py", "test_time_optimal_length.py"],
      "the conditions use ω instead of the damped ω_d (V and its rows alike)"),
    m("zvdd-rows-dropped", "shaping", "flyingbelt/shaping/conditions.py",
      "    if mode.order >= 2:\n", "    if mode.order > 2:\n",
      ["test_shaper_properties.py", "test_shaper_closed_forms.py"],
      "order 2 (ZVDD) gets no second-derivative rows"),
    m("dc-gain-row", "shaping", "flyingbelt/shaping/conditions.py",
      "    b[-1] = 1.0 / np.sqrt(n)\n", "    b[-1] = 1.0 / n\n",
      ["test_shaper_properties.py", "test_shaper_closed_forms.py"],
      "the unity-DC-gain row asks for Σh = 1/√n"),
    m("smoothed-length-floor", "shaping", "flyingbelt/shaping/__init__.py",
      "    return n_min + round(s_f * n_min)\n", "    return n_min + int(s_f * n_min)\n",
      ["test_shaper_properties.py", "test_cli_design.py"],
      "n = n_min + ⌊s_f n_min⌋ instead of the paper's rounding"),
    # -- identification ----------------------------------------------------------------------
    m("series-omega-bias", "identify", "flyingbelt/identify/series.py",
      "om, xi = float(p[2 * j]), float(p[2 * j + 1])",
      "om, xi = float(p[2 * j]) * 1.005, float(p[2 * j + 1])",
      ["test_identify_series.py", "test_cli_identify.py"],
      "the time-series ω estimate biased by +0.5 %"),
    m("series-intervals-wide", "identify", "flyingbelt/identify/series.py",
      "    q = stats.norm.ppf(0.5 + confidence / 2)\n",
      "    q = 3 * stats.norm.ppf(0.5 + confidence / 2)\n",
      ["test_identify_series.py"],
      "the time-series intervals three times too wide"),
    m("periods-outlier-kept", "identify", "flyingbelt/identify/periods.py",
      "keep = np.abs(z - np.median(z)) <= 4 * max(mad, 1.0)",
      "keep = np.abs(z - np.median(z)) <= 40 * max(mad, 1.0)",
      ["test_identify_periods.py", "test_cli_identify.py"],
      "a miscounted stopwatch trial is no longer dropped"),
    m("periods-reaction-sd", "identify", "flyingbelt/identify/periods.py",
      "        sd = math.sqrt(2) * reaction_sd_s / c\n", "        sd = reaction_sd_s / c\n",
      ["test_identify_periods.py"],
      "the period's reaction-time error loses its √2 (two clicks)"),
    # -- planning ----------------------------------------------------------------------------
    m("follower-skips-accel-check", "planning", "flyingbelt/planning.py",
      "track = (within_speed and abs(v_track - v) <= dv_max * (1 + 1e-6) and can_stop)",
      "track = (within_speed and can_stop)",
      ["test_planning.py"],
      "the Python follower skips its acceleration check while tracking"),
    m("follower-skips-speed-check", "planning", "flyingbelt/planning.py",
      "        within_speed = abs(v_track) <= v_max\n        step = smooth[k] - hist[0]",
      "        within_speed = True\n        step = smooth[k] - hist[0]",
      ["test_planning.py"],
      "the Python follower skips its speed check while tracking"),
    m("follower-no-quantised", "planning", "flyingbelt/planning.py",
      "can_stop) or \\\n            _quantised(e, p, hist,",
      "can_stop) or \\\n            False and _quantised(e, p, hist,",
      ["test_planning.py"],
      "the Python follower takes whole-step rounding as acceleration again (no quantised rule)"),
    m("shortest-path-floor", "planning", "flyingbelt/planning.py",
      "math.floor((previous_rad - target_rad) / (2 * math.pi) + 0.5)",
      "math.floor((previous_rad - target_rad) / (2 * math.pi))",
      ["test_planning.py"],
      "the limiter rounds the number of turns down instead of to the nearest"),
    # -- vision ------------------------------------------------------------------------------
    Mutation("home-dropped-both-ways", "vision", (
        ("flyingbelt/vision/geometry.py", "angle = math.atan2(-dy, dx) - self.home_rad",
         "angle = math.atan2(-dy, dx)"),
        ("flyingbelt/vision/geometry.py", "        a = angle_rad + self.home_rad\n",
         "        a = angle_rad\n")),
        ("test_vision_home.py", "test_vision.py"),
        "the vision's home offset dropped, in both directions"),
    m("home-dropped-reading", "vision", "flyingbelt/vision/geometry.py",
      "angle = math.atan2(-dy, dx) - self.home_rad", "angle = math.atan2(-dy, dx)",
      ["test_vision_home.py", "test_vision.py"],
      "pixel → angle forgets the home offset"),
    m("home-dropped-rendering", "vision", "flyingbelt/vision/geometry.py",
      "        a = angle_rad + self.home_rad\n", "        a = angle_rad\n",
      ["test_vision_home.py", "test_vision.py"],
      "angle → pixel forgets the home offset"),
    m("policy-farthest-visitor", "vision", "flyingbelt/vision/policy.py",
      "tid, angle, _ = min(visitors, key=lambda v: v[2])",
      "tid, angle, _ = max(visitors, key=lambda v: v[2])",
      ["test_vision.py"],
      "the policy follows the farthest visitor"),
    m("monitor-arrow-without-home", "vision", "flyingbelt/vision/monitor.py",
      "        a = record.target + camera.home_rad\n", "        a = record.target\n",
      ["test_vision_home.py", "test_vision.py"],
      "the monitor's arrow forgets the home offset"),
    # -- the link (host side) ----------------------------------------------------------------
    m("client-ignores-reply-checksum", "link", "flyingbelt/device/*.py",
      "    if not ok_sum:\n", "    if False:\n",
      DEVICE, "the client stops verifying reply checksums"),
    m("client-wrong-command-checksum", "link", "flyingbelt/device/*.py",
      'line = f"{body}*{checksum(body):02X}\\n"', 'line = f"{body}*{checksum(body) ^ 1:02X}\\n"',
      DEVICE, "the client's command checksum is off by one bit"),
    # -- firmware core (C++: rebuild, ctest, then the device tests) ----------------------------
    m("fw-T-without-checksum", "firmware", CORE,
      "if (cmd.needs_checksum && !f.checked)",
      'if (cmd.needs_checksum && !f.checked && strcmp(c, "T") != 0)',
      DEVICE, "the firmware accepts T without a checksum"),
    m("fw-checksum-not-compared", "firmware", CORE,
      "xor_checksum(buf, size_t(star - buf)) != uint8_t(hi * 16 + lo))",
      "false)",
      DEVICE, "the firmware accepts any *HH checksum"),
    m("fw-reply-checksum-off", "firmware", CORE,
      '"*%02X", xor_checksum(out, n));', '"*%02X", xor_checksum(out, n) ^ 1);',
      DEVICE, "the firmware's replies carry a wrong checksum"),
    m("fw-follower-skips-accel-check", "firmware", CORE,
      "const bool within_accel = fabs(v_track - v) <= dv_max * (1 + 1e-6);",
      "const bool within_accel = true;",
      DEVICE, "the C++ follower skips its acceleration check while tracking"),
    m("fw-follower-no-quantised", "firmware", CORE,
      "const bool track = (within_speed && within_accel && can_stop) || quantised;",
      "const bool track = (within_speed && within_accel && can_stop) || (quantised && false);",
      ["test_device_board_model.py"],
      "the C++ follower takes whole-step rounding as acceleration again (no quantised rule)"),
    m("fw-fir-drops-last-tap", "firmware", CORE,
      "  for (size_t i = 0; i < n_; ++i) {\n    const float p = taps_[i] * ring_[j];",
      "  for (size_t i = 0; i + 1 < n_; ++i) {\n    const float p = taps_[i] * ring_[j];",
      DEVICE, "the firmware's FIR forgets its last tap"),
    m("fw-store-skips-crc", "firmware", CORE,
      "  if (taps_crc(stage_, sn_) != scrc_)\n", "  if (false)\n",
      DEVICE, "the coefficient store commits an upload whose CRC is wrong"),
    m("fw-router-edge-inclusive", "firmware", CORE,
      "while (k + 1 < k_ && size > edges_[k]) ++k;",
      "while (k + 1 < k_ && size >= edges_[k]) ++k;",
      ("test_device_strategy.py",), "the router sends a move on an edge to the larger class"),
    m("fw-router-no-levels", "firmware", CORE,
      "    shift_class(c_[j], m);\n    shift_class(c_[0], -m);\n", "",
      ("test_device_strategy.py",), "the router lets a class's level grow beyond a turn"),
    m("model-router-routes-by-signed-size", "link", "flyingbelt/device/board_model.py",
      "        size = abs(d)\n", "        size = d\n",
      ("test_device_strategy.py",), "the board model routes every move back to class 0"),
    m("model-router-edge-inclusive", "link", "flyingbelt/device/board_model.py",
      "while k + 1 < k_ and size > edges[k]:", "while k + 1 < k_ and size >= edges[k]:",
      ("test_device_strategy.py",), "the board model sends a move on an edge to the larger class"),
    m("strategy-edges-floor", "link", "flyingbelt/device/strategy_files.py",
      "return [round(e / (2 * math.pi) * steps_per_rev) for e in strategy.edges_rad]",
      "return [int(e / (2 * math.pi) * steps_per_rev) for e in strategy.edges_rad]",
      ("test_device_strategy_files.py", "test_device_strategy.py"),
      "a strategy's edges rounded down to whole steps instead of to the nearest"),
    m("strategy-equal-edges-allowed", "link", "flyingbelt/device/strategy_files.py",
      "            b <= a for a, b in itertools.pairwise(e)):",
      "            b < a for a, b in itertools.pairwise(e)):",
      ("test_device_strategy_files.py", "test_device_strategy.py"),
      "two equal edges (an empty class) pass as increasing"),
    m("strategy-upload-classes-reversed", "link", "flyingbelt/device/strategy_upload.py",
      'np.asarray(s.taps, dtype="<f4") for s in strategy.shapers])',
      'np.asarray(s.taps, dtype="<f4") for s in reversed(strategy.shapers)])',
      ("test_device_strategy.py",), "a strategy's taps uploaded last class first"),
    # -- shaping: the fast design's shortcuts --------------------------------------------------
    m("lp-proof-misses-a-column", "shaping", "flyingbelt/shaping/lp.py",
      "float(np.max(y @ A[:, :end - 1])) < yb - margin",
      "float(np.max(y @ A[:, :end - 2])) < yb - margin",
      ("test_shaping_speed_paths.py", "test_time_optimal_length.py"),
      "the vertex's Farkas proof of n_min skips the column just before the last tap"),
    m("lp-proof-wrong-basis-row", "shaping", "flyingbelt/shaping/lp.py",
      "    e[-1] = 1.0\n    try:\n        y = np.linalg.solve(A[:, support].T, e)",
      "    e[0] = 1.0\n    try:\n        y = np.linalg.solve(A[:, support].T, e)",
      ("test_shaping_speed_paths.py",),
      "the vertex's proof pivots on the first tap's row of the basis inverse, not the last's"),
    m("rows-prefix-from-the-end", "shaping", "flyingbelt/shaping/cache.py",
      "    return full[:, :n]\n", "    return full[:, full.shape[1] - n:]\n",
      ("test_shaping_speed_paths.py",),
      "the cached condition rows cut to the last n columns instead of the first n"),
    m("blas-limit-restored-by-inner", "shaping", "flyingbelt/shaping/threads.py",
      "            if _users == 0:\n                _limiter.restore_original_limits()\n"
      "                _limiter = None\n",
      "            _limiter.restore_original_limits()\n            if _users == 0:\n"
      "                _limiter = None\n",
      ("test_shaping_speed_paths.py",),
      "every design's exit restores the BLAS threads, also while another design runs"),
    # -- the fleet ---------------------------------------------------------------------------
    m("agent-connected-at-connack", "fleet", "flyingbelt/fleet/agent.py",
      "        self.count.broker_reconnects += 1  # connections so far; reported minus the first\n",
      "        self.count.broker_reconnects += 1\n        self.connected.set()\n",
      ("test_fleet_subscriptions.py",),
      "the agent says connected on the CONNACK, before the broker granted its subscriptions"),
    m("agent-duplicate-target-forwarded", "fleet", "flyingbelt/fleet/agent.py",
      "if t.t_us <= self._last_t_us:", "if t.t_us < self._last_t_us:",
      ("test_fleet_payloads.py",), "a target sent twice (same time stamp) reaches the board twice"),
    m("agent-late-target-ms", "fleet", "flyingbelt/fleet/agent.py",
      "            if delta - offset > MAX_AGE_S:\n",
      "            if delta - offset > MAX_AGE_S * 1e3:\n",
      ("test_fleet_payloads.py",), "a target's age compared with 250 s instead of 250 ms"),
    m("agent-ota-topic-takes-any-line", "fleet", "flyingbelt/fleet/agent.py",
      "                if fields[0] not in OTA_COMMANDS:\n", "                if False:\n",
      ("test_fleet_ota.py", "test_fleet_security.py"),
      "the agent forwards any line published on the ota topic (UB, LIMITS, ...) to the board"),
    m("client-wait-status-any-belt", "fleet", "flyingbelt/fleet/client.py",
      "wait_for(lambda: all(b in self.status for b in belts), timeout_s)",
      "wait_for(lambda: any(b in self.status for b in belts), timeout_s)",
      ("test_fleet_subscriptions.py", "test_fleet_upload.py"),
      "wait_status stops waiting once the first of the belts' statuses came"),
    m("client-upload-offline-unchecked", "fleet", "flyingbelt/fleet/client.py",
      '        if st is not None and not st.get("online"):', "        if False:",
      ("test_fleet_upload.py",), "an upload to a belt whose agent is offline is sent anyway"),
    m("mqtt-subscribe-refusal-ignored", "fleet", "flyingbelt/fleet/mqtt.py",
      "    if refused:\n        raise ConnectionError(f\"the broker refused the subscriptions",
      "    if False:\n        raise ConnectionError(f\"the broker refused the subscriptions",
      ("test_fleet_subscriptions.py",), "subscribe() ignores the topics the broker refused"),
    m("nodelay-off", "fleet", "flyingbelt/fleet/nodelay.py",
      "socket.TCP_NODELAY, 1)", "socket.TCP_NODELAY, 0)",
      ("test_fleet_broker_restart.py",), "Nagle's algorithm left on (TCP_NODELAY 0)"),
    m("topics-del-is-printable", "fleet", "flyingbelt/fleet/topics.py",
      '_PRINTABLE = re.compile(rb"[\\x20-\\x7e]*")', '_PRINTABLE = re.compile(rb"[\\x20-\\x7f]*")',
      ("test_fleet_payloads.py",), "a payload's DEL byte (0x7F) passes as printable"),
    m("ota-chunk-index-not-offset", "fleet", "flyingbelt/fleet/ota.py",
      'out.append(line("OC", off, image[off:off + CHUNK_BYTES].hex()))',
      'out.append(line("OC", off // CHUNK_BYTES, image[off:off + CHUNK_BYTES].hex()))',
      ("test_fleet_ota.py",), "the OTA chunks numbered by index instead of by byte offset"),
    # -- the twin ----------------------------------------------------------------------------
    m("twin-lag-leads", "twin", "flyingbelt/twin/metrics.py",
      "e = wrap(epsilon2[j:] - bearing[:bearing.size - j])",
      "e = wrap(epsilon2[:epsilon2.size - j] - bearing[j:])",
      ("test_twin_metrics.py",), "the lag search shifts the buckle ahead of its visitor"),
    m("twin-facing-median", "twin", "flyingbelt/twin/metrics.py",
      "d(float(np.percentile(e, 95)))", "d(float(np.percentile(e, 50)))",
      ("test_twin_metrics.py",), "the facing error's 95th percentile is the median"),
    m("twin-held-targets-undelayed", "twin", "flyingbelt/twin/targets.py",
      "    times = np.array([r.t + delay_s for r in records])\n",
      "    times = np.array([r.t for r in records])\n",
      ("test_twin_metrics.py",), "a camera frame's target acts at once, not after its delay"),
    m("twin-virtual-trace-head", "twin", "flyingbelt/twin/firmware.py",
      "[-len(angles_deg):]", "[:len(angles_deg)]",
      ("test_twin_firmware.py",), "the virtual board's stage read from the trace's first rows"),
    m("crowd-belts-half-apart", "twin", "flyingbelt/twin/crowd.py",
      "            if math.dist(a, b) < 2 * r:\n", "            if math.dist(a, b) < r:\n",
      ("test_twin_crowd.py",), "two belts' keep-out circles may overlap"),
    # -- gentle moves ------------------------------------------------------------------------
    m("gentle-no-half-way", "moves", "flyingbelt/moves/gentle.py",
      "done = [(spec.half_s, 0.5)]", "done = [(spec.half_s, 0.0)]",
      ("test_moves_gentle.py",), "the gentle class need not be half-way by its time"),
    m("gentle-loose-swing", "moves", "flyingbelt/moves/gentle.py",
      "return _pad(rows, s=-ones), bounds + offsets",
      "return _pad(rows, s=-ones), 3 * bounds + offsets",
      ("test_moves_gentle.py",), "the swing cuts allow three times the bound"),
    m("gentle-linear-deflection", "moves", "flyingbelt/moves/gentle.py",
      "self.turn = TurnDeflection(modes, ts_s, n, WINDOW_S, weights, swing)",
      'self.turn = TurnDeflection(modes, ts_s, n, WINDOW_S, weights, "no swing")',
      ("test_moves_gentle.py",), "the gentle class designed on the linear deflection map"),
    m("gentle-full-acceleration", "moves", "flyingbelt/moves/gentle.py",
      "return 1.0 / (1.0 + min(self.moves_rad) / max(self.moves_rad))", "return 1.0",
      ("test_moves_gentle.py",), "no acceleration kept for a move that starts mid-turn"),
    m("gentle-no-residual-bound", "moves", "flyingbelt/moves/gentle.py",
      "residual_rad: float | None = math.radians(0.8)", "residual_rad: float | None = None",
      ("test_moves_gentle.py",), "what the swing leaves across the buckle's radius unbounded"),
    m("gentle-residual-off-as-nominal", "moves", "flyingbelt/moves/gentle.py",
      "if self.residual_rad is None or factor == 1.0 or self.residual_off_rad is None:",
      "if True:",
      ("test_moves_gentle.py",), "the swing's residual bound as tight off the nominal belt"),
    m("gentle-facing-as-half", "moves", "flyingbelt/moves/gentle.py",
      "done.append((spec.facing_s, spec.facing_share))", "done.append((spec.facing_s, 0.5))",
      ("test_moves_gentle.py",), "the facing time asks only half the move done by then"),
    m("gentle-edge-60", "moves", "flyingbelt/moves/strategy.py",
      "edge_rad = followable_move_rad(small, *limits)", "edge_rad = DEFAULT_EDGE",
      ("test_moves_gentle.py",), "the gentle strategy's H2 class takes moves up to 60°"),
    m("turn-deflection-no-back-rotation", "moves", "flyingbelt/moves/turn_deflection.py",
      "np.imag(np.conj(e[self.at]) * z)", "np.imag(z)",
      ("test_moves_turn_deflection.py",), "the swing's offset not seen across the buckle"),
    m("turn-deflection-jacobian", "moves", "flyingbelt/moves/turn_deflection.py",
      "d_alpha[np.arange(self.n), self.at] += ", "d_alpha[np.arange(self.n), self.at] -= ",
      ("test_moves_turn_deflection.py",), "the Jacobian's term of the turning direction"),
    m("turn-residual-no-phase", "moves", "flyingbelt/moves/swing.py",
      "turn = np.exp(2j * move_rad)", "turn = 1.0",
      ("test_moves_turn_deflection.py", "test_moves_gentle.py"),
      "the swing across the buckle's radius without the turn's phase"),
    m("swing-size-one-integral", "moves", "flyingbelt/moves/swing.py",
      "summed = rows[:, 0, :, None, :] + rows[:, 1, None, :, :]",
      "summed = rows[:, 0, :, None, :] + rows[:, 0, None, :, :]",
      ("test_moves_swing.py", "test_moves_gentle.py"),
      "the swing's size cut on I₊ twice instead of I₊ and I₋"),
    m("gentle-any-orientation-ignored", "moves", "flyingbelt/moves/gentle.py",
      "cuts = amplitude_cuts if self.spec.residual_any_orientation else across_cuts",
      "cuts = across_cuts",
      ("test_moves_gentle.py",), "the swing's size in any orientation never bounded"),
    m("swing-size-difference", "moves", "flyingbelt/moves/turn_deflection.py",
      "return float(c_swing * (abs(i_plus) + abs(i_minus)))",
      "return float(c_swing * abs(abs(i_plus) - abs(i_minus)))",
      ("test_moves_gentle.py",), "the most a later turn shows taken as the least"),
    m("calm-no-off-frequency", "moves", "flyingbelt/moves/calm.py",
      "for f, b in zip(self.factors, self.settle_off_rad, strict=True)]",
      "for f, b in zip(self.factors, self.settle_off_rad, strict=True)][:0]",
      ("test_moves_calm.py",), "the calm class not bounded on belts ±5 % off"),
    m("calm-tail-rank-one", "moves", "flyingbelt/moves/calm.py",
      "r = max(1, int(np.sum(sv > tol * sv[0])))", "r = 1",
      ("test_moves_calm.py",), "the calm class's tails kept on one coordinate only"),
    m("calm-full-acceleration-ends", "moves", "flyingbelt/moves/calm.py",
      "dx[0] = dx[-1] = dh  # from and to rest: one tap", "dx[0] = dx[-1] = dh * spec.step",
      ("test_moves_calm.py",), "the calm class's first and last knots jump from rest"),
    m("calm-off-bounds-alike", "moves", "flyingbelt/moves/calm.py",
      "settle_off_rad: tuple[float, ...] = _deg(0.47, 0.38)",
      "settle_off_rad: tuple[float, ...] = _deg(0.4, 0.4)",
      ("test_moves_calm.py",), "the calm class bounded alike on both sides of the nominal belt"),
    m("calm-energy-largest-only", "moves", "flyingbelt/moves/calm.py",
      "energy_moves_rad: tuple[float, ...] = _deg(90, 120, 150, 180)",
      "energy_moves_rad: tuple[float, ...] = _deg(180)",
      ("test_moves_calm.py",), "the calm class's energy counts the largest turn only"),
    m("calm-energy-unnormalised", "moves", "flyingbelt/moves/calm.py",
      "return (max(self.moves_rad) / move_rad) ** 2", "return 1.0",
      ("test_moves_calm.py",), "the calm class's turns counted by their absolute deflection"),
    m("descend-keeps-worse-steps", "moves", "flyingbelt/moves/trust_region.py",
      "if value < current:", "if value < current or radius < radius_max:",
      ("test_moves_calm.py",), "the trust region takes steps that raise the merit"),
    m("swift-whole-step-margin", "moves", "flyingbelt/moves/minimax.py",
      "a_margin = limits.a_margin(ts_s) if swift is None else QUANTISED_A_MARGIN",
      "a_margin = limits.a_margin(ts_s)",
      ("test_moves_swift.py",), "the swift class keeps the whole-step acceleration margin"),
    m("swift-design-move-only", "moves", "flyingbelt/moves/minimax.py",
      "fractions = (1.0,) if swift is None else swift.moves", "fractions = (1.0,)",
      ("test_moves_swift.py",), "the swift class's worst taken at its design move only"),
    m("swift-no-twist-bound", "moves", "flyingbelt/moves/minimax.py",
      "b_lim = np.concatenate([b_lim, np.full(2 * n, swift.twist_max_rad)])",
      "b_lim = np.concatenate([b_lim, np.full(2 * n, 10 * swift.twist_max_rad)])",
      ("test_moves_swift.py",), "the twist on the way is not bounded"),
    m("swift-nominal-unweighted", "moves", "flyingbelt/moves/minimax.py",
      "nominal = 1.0 if swift is None else swift.nominal_weight", "nominal = 1.0",
      ("test_moves_swift.py",), "the nominal swing frequency weighs like the band's edges"),
    m("deflection-weights-ignored", "moves", "flyingbelt/moves/deflection.py",
      "if weights is None else np.asarray(weights, float)",
      "if True else np.asarray(weights, float)",
      ("test_moves_deflection.py",), "the belt's participations are ignored"),
    m("deflection-step-not-ramp", "moves", "flyingbelt/moves/deflection.py",
      "U=np.minimum(t / ts_s, 1.0)", "U=np.ones_like(t)",
      ("test_moves_deflection.py",), "the stage jumps instead of moving over the tick"),
    # -- the follower a strategy needs -------------------------------------------------------
    m("app-monitor-target-unwrapped", "app", "flyingbelt/app/ui/monitor.py",
      "{wrap_deg(target):.2f}</span>", "{target:.2f}</span>",
      ("test_app_logic.py",), "the monitor shows the board's target with its turns, off the dial"),
    m("follower-old-board-unchecked", "device", "flyingbelt/device/strategy_upload.py",
      "    if not board.quantised_follower:", "    if False:",
      ("test_device_follower_needs.py",),
      "a board without the quantised follower takes a strategy designed for it"),
    m("follower-needs-no-ends", "device", "flyingbelt/device/follower_needs.py",
      "h = np.concatenate([[0.0], np.asarray(taps, dtype=float), [0.0]])",
      "h = np.asarray(taps, dtype=float)",
      ("test_device_follower_needs.py",), "the jumps from and to rest ask no acceleration"),
    m("hello-no-follower", "firmware", CORE,
      '"\n           " follower=quantised",', '"\n           "",',
      ("test_device_follower_needs.py",), "HELLO does not say the follower is quantised"),
]


# -- running ---------------------------------------------------------------------------------
def resolve(root: Path, mut: Mutation) -> list[tuple[Path, str, str]] | str:
    """The concrete (file, old, new) edits, or the reason the mutation is stale."""
    out = []
    for pattern, old, new in mut.edits:
        files = sorted(Path(p) for p in glob.glob(str(root / pattern)))
        hits = [(f, f.read_text().count(old)) for f in files if f.is_file()]
        hits = [(f, c) for f, c in hits if c]
        if not hits:
            return f"stale: text not found in {pattern}"
        if len(hits) > 1 or hits[0][1] > 1:
            return f"stale: text ambiguous in {pattern}"
        out.append((hits[0][0], old, new))
    return out


def run(cmd: list[str], cwd: Path, env: dict, timeout: float = 1800) -> tuple[int, str]:
    try:
        r = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True,
                           timeout=timeout)
        return r.returncode, r.stdout + r.stderr
    except subprocess.TimeoutExpired:
        return -1, "timeout"


def build_firmware(root: Path, env: dict) -> tuple[bool, str]:
    bdir = root / "build" / "host"
    for cmd in (["cmake", "-S", "firmware/host", "-B", str(bdir), "-DCMAKE_BUILD_TYPE=Release"],
                ["cmake", "--build", str(bdir), "-j", "2"]):
        code, out = run(cmd, root, env)
        if code != 0:
            return False, out[-1500:]
    return True, ""


def ctest(root: Path, env: dict) -> bool:
    code, _ = run(["ctest", "--output-on-failure"], root / "build" / "host", env)
    return code == 0


def pytest_files(root: Path, env: dict, files: list[str], extra: list[str],
                 stop_first: bool = True) -> list[str]:
    """The failing tests, each file run with -x (so at most the first per file) unless not
    ``stop_first``."""
    failed = []
    for f in files:
        cmd = [sys.executable, "-m", "pytest", f"tests/{f}", *(["-x"] if stop_first else []),
               "-q", "-p", "no:cacheprovider", "-rfE", *extra]
        code, out = run(cmd, root, env)
        if code == 0:
            continue
        names = re.findall(r"^(?:FAILED|ERROR) (\S+)", out, flags=re.M)
        failed += [n.removeprefix("tests/") for n in names] or [f"{f} (exit {code})"]
    return failed


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", action="append", default=[],
                    help="run mutations whose name contains this (repeatable)")
    ap.add_argument("--python-only", action="store_true", help="skip the firmware mutations")
    ap.add_argument("--all", action="store_true",
                    help="also run the whole pytest suite on each mutation")
    ap.add_argument("--list", action="store_true", help="list the mutations and exit")
    ap.add_argument("--no-x", action="store_true",
                    help="run each test file to its end: list every test that catches")
    ap.add_argument("--keep", action="store_true", help="keep the temporary copy")
    args = ap.parse_args(argv)
    chosen = [x for x in MUTATIONS
              if (not args.only or any(o in x.name for o in args.only))
              and not (args.python_only and x.firmware)]
    tmp = Path(tempfile.mkdtemp(prefix="flyingbelt-mutations-"))
    root = tmp / "repo"
    shutil.copytree(REPO, root, ignore=IGNORE)
    env = {**os.environ, "PYTHONPATH": str(root), "FLYINGBELT_QUICK": "1", "MPLBACKEND": "Agg"}
    try:
        if args.list:
            for x in chosen:
                r = resolve(root, x)
                print(f"{x.name:34} {x.area:9} {r if isinstance(r, str) else 'applies'}")
            return 0
        code, where = run([sys.executable, "-c", "import flyingbelt; print(flyingbelt.__file__)"],
                          root, env)
        if code != 0 or not where.strip().startswith(str(root)):
            print(f"the copy's package is not the one imported: {where.strip()}", file=sys.stderr)
            return 2
        if any(x.firmware for x in chosen):
            ok, log = build_firmware(root, env)
            if not ok or not ctest(root, env):
                print(f"the unmutated firmware does not build or pass ctest:\n{log}",
                      file=sys.stderr)
                return 2
        rows = []
        for i, x in enumerate(chosen, 1):
            t0 = time.time()
            edits = resolve(root, x)
            print(f"[{i}/{len(chosen)}] {x.name} ...", file=sys.stderr, flush=True)
            if isinstance(edits, str):
                rows.append((x, "stale", edits))
                continue
            saved = {f: f.read_text() for f, _, _ in edits}
            try:
                for f, old, new in edits:
                    f.write_text(f.read_text().replace(old, new, 1))
                caught: list[str] = []
                verdict = None
                if x.firmware:
                    ok, log = build_firmware(root, env)
                    if not ok:
                        verdict = "build fails"
                    elif not ctest(root, env):
                        caught.append("ctest")
                if verdict is None:
                    caught += pytest_files(root, env, list(x.tests), [], not args.no_x)
                    if args.all:
                        suite = pytest_files(root, env, [""], ["-n", "2", "--dist", "loadfile"])
                        caught += [f"suite: {s}" for s in suite if s not in caught]
                    verdict = "yes" if caught else "NO"
                rows.append((x, verdict, ", ".join(caught) or "-"))
            finally:
                for f, text in saved.items():
                    f.write_text(text)
                    os.utime(f)  # newer than any build or numba cache made from the mutant
                if x.firmware:
                    build_firmware(root, env)
            print(f"    {rows[-1][1]} ({time.time() - t0:.0f} s)", file=sys.stderr, flush=True)
        print("| mutation | area | caught? | by which tests |")
        print("| --- | --- | --- | --- |")
        for x, verdict, by in rows:
            print(f"| {x.description} (`{x.name}`) | {x.area} | {verdict} | {by} |")
        gaps = sum(v == "NO" for _, v, _ in rows)
        stale = sum(v == "stale" for _, v, _ in rows)
        print(f"\n{len(rows)} mutations: {len(rows) - gaps - stale} caught or refused by the "
              f"build, {gaps} not caught, {stale} stale")
        return 1 if gaps else 0
    finally:
        if args.keep:
            print(f"copy kept in {root}", file=sys.stderr)
        else:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())

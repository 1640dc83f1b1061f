"""What the belt does on its own: idle angle and delay, deadband (``vision.toml``'s policy) and
the stage's speed and acceleration limits (``app.toml``) — checked, and as board commands."""

from __future__ import annotations

from dataclasses import replace

from flyingbelt.app.fields import FieldError, Limits
from flyingbelt.app.settings import APP_LIMITS, AppSettings
from flyingbelt.device.protocol import UNLIMITED_RANGE_DEG
from flyingbelt.vision.config import VisionConfig

POLICY_LIMITS = {
    "idle_deg": Limits("idle angle", "°", -360.0, 360.0),
    "idle_delay_s": Limits("idle delay", "s", 0.0, 86400.0),
    "deadband_deg": Limits("deadband", "°", 0.0, 90.0),
}

#: The limiter's range is left unlimited (the belt may turn for months, the board re-bases its
#: step counts only then).
UNLIMITED_DEG = UNLIMITED_RANGE_DEG


def set_policy(cfg: VisionConfig, name: str, value) -> VisionConfig:
    """``cfg`` with one policy value changed; ``FieldError`` (nothing changed) if it is bad."""
    if name not in POLICY_LIMITS:
        raise FieldError(name, f"unknown behaviour setting {name!r}")
    v = POLICY_LIMITS[name].check(name, value)
    key = "threshold_deg" if name == "deadband_deg" else name
    return replace(cfg, **{key: v})


def policy_values(cfg: VisionConfig) -> dict[str, float]:
    return {"idle_deg": cfg.idle_deg, "idle_delay_s": cfg.idle_delay_s,
            "deadband_deg": cfg.threshold_deg}


def limits_args(app: AppSettings) -> tuple[float, float, float, float]:
    """The board's ``LIMITS min max speed accel`` [deg, deg, deg/s, deg/s²]."""
    for name in ("speed_deg_s", "accel_deg_s2"):
        APP_LIMITS[name].check(name, getattr(app, name))
    return -UNLIMITED_DEG, UNLIMITED_DEG, app.speed_deg_s, app.accel_deg_s2

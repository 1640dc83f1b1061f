"""Degrees ↔ radians, in one place: degrees live only at the edges (CLI, plots, files, serial)."""

from __future__ import annotations

import numpy as np

DEG = np.pi / 180.0  # [rad] per degree


def deg2rad(x_deg):
    """Degrees → radians (scalars or arrays)."""
    return np.asarray(x_deg, dtype=float) * DEG if np.ndim(x_deg) else float(x_deg) * DEG


def rad2deg(x_rad):
    """Radians → degrees (scalars or arrays)."""
    return np.asarray(x_rad, dtype=float) / DEG if np.ndim(x_rad) else float(x_rad) / DEG

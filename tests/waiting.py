"""Waiting for something that happens in another process (a broker, an agent, a board)."""

import time


def wait_for(pred, timeout_s: float, step_s: float = 0.05) -> bool:
    """Poll ``pred`` until it holds or ``timeout_s`` passes; its last value."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if pred():
            return True
        time.sleep(step_s)
    return pred()

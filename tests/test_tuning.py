import numpy as np

from flyingbelt.shaping import design
from flyingbelt.tuning import shaped_move


def test_shaper_from_the_models_modes_cancels_the_linear_residual(paper_linear):
    raw = shaped_move(paper_linear, None, np.pi)
    s = design(paper_linear.modal_set(), 0.01, 0.15)
    mv = shaped_move(paper_linear, s, np.pi)
    assert abs(mv.alpha[-1] - np.pi) < 1e-12 and np.all(np.diff(mv.alpha) >= -1e-15)
    assert mv.residual_pkpk() < 1e-6 * raw.residual_pkpk()


def test_mistuned_shaper_leaves_a_residual(paper_linear):
    # designed 10 % below the true torsion frequency: the residual is no longer negligible
    modes = paper_linear.modal_set()
    from flyingbelt.modes import ModalSet, Mode
    off = ModalSet((modes[0], Mode(0.9 * modes[1].omega, 0.0, "torsion")))
    mv = shaped_move(paper_linear, design(off, 0.01, 0.15), np.pi)
    assert mv.residual_pkpk() > 1e-3

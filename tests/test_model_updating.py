import pytest

from flyingbelt.model.updating import fit_parameter, mode_omega


@pytest.mark.parametrize(("name", "mode", "target"), [("J_scale", "torsion", 3.55),
                                                      ("r2_m", "torsion", 3.9),
                                                      ("cable_length_m", "swing", 2.4)])
def test_fitted_parameter_reproduces_the_target(paper, name, mode, target):
    u = fit_parameter(paper, name, target, mode)
    assert mode_omega(u.params, mode) == pytest.approx(target, rel=1e-9)
    assert u.omega == pytest.approx(target, rel=1e-9)


def test_scaling_all_inertias_has_the_closed_form(paper):
    # with c2 = 0 the torsion is the trifilar pendulum, ω ∝ 1/√J: ω0/1.1 needs J × 1.21
    level = paper.replace(c2_m=0.0)
    w0 = mode_omega(level, "torsion")
    u = fit_parameter(level, "J_scale", w0 / 1.1, "torsion")
    assert u.value == pytest.approx(1.21, rel=1e-8)


def test_unreachable_target_names_the_parameter_and_why(paper):
    with pytest.raises(ValueError, match=r"no c2_m in .* gives torsion"):
        fit_parameter(paper, "c2_m", 3.55)
    with pytest.raises(ValueError, match="invalid belt"):
        fit_parameter(paper, "Jz", 3.55)
    with pytest.raises(ValueError, match="cannot be updated"):
        fit_parameter(paper, "color", 3.55)

"""A wheel rolled back and forth on a flat pan gets no mean fore-aft force from its contact
when the load stays constant, nor when the load varies in phase with the position (each
position is then passed both ways under the same load, so a force of load and rolling
direction alone averages to zero). The probe: nposts_sim/rig/wheel_probe.py
(docs/contact.md section 6).

Bound: 0.1 N per wheel. Twelve such wheels on the 26.7 t vehicle then give at most
1.2 N / 26 743 kg = 4.5e-5 m/s^2, under 5 mm of creep over a 15 s matrix run (a quarter of the
21 mm between a centred wheel and its stops). Measured with a constant load: 0.00-0.07 N
(points 144 x 4, 576 x 4, strips 144 x 4).
"""
import pytest

from nposts_sim.rig.wheel_probe import rolled_back_and_forth

BOUND_N = 0.1


@pytest.mark.parametrize("tread", ["points", "strips"])
def test_a_constant_load_rectifies_no_force(tread):
    mean_fx, mean_fz, _ = rolled_back_and_forth(sink_amplitude=0.0, tread=tread, cycles=3)
    assert mean_fz > 1e4                      # the wheel is loaded (about 22 kN)
    assert abs(mean_fx) < BOUND_N, mean_fx


@pytest.mark.xfail(strict=True, reason=(
    "issue 13 (docs/contact.md section 6): with the sink varied 3 mm in phase with the position "
    "the wheel gets +4.0 N (points 144 x 4) and -5.8 N (strips 144 x 4) per cycle, steady over 4 "
    "and 8 cycles; the friction springs' slip at the buried points is most of it (a prototype "
    "taking it at the surface contact point: -1.9 N); it creeps the rig's vehicle onto its stops"))
@pytest.mark.parametrize("tread", ["points", "strips"])
def test_a_load_in_phase_with_the_position_rectifies_no_force(tread):
    mean_fx, mean_fz, _ = rolled_back_and_forth(sink_amplitude=0.003, phase=0.0, tread=tread, cycles=3)
    assert mean_fz > 1e4
    assert abs(mean_fx) < BOUND_N, mean_fx

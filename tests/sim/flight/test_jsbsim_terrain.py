"""JSBSim over terrain: the ground elevation under the aircraft is set every guidance step."""

from __future__ import annotations

import pytest

from sim.flight.jsbsim_plant import JSBSimPlant


@pytest.mark.jsbsim
def test_height_above_a_slope_is_z_minus_the_ground():
    plant = JSBSimPlant(rate_hz=120.0)
    plant.set_terrain(lambda x, y: 0.1 * x)  # rises 10 m per 100 m east
    st = plant.reset(0.0, 0.0, 60.0, 0.0, 17.0)  # heading east, up the slope
    assert st.alt_agl_m == pytest.approx(60.0, abs=0.05)
    ctl = plant.trim_controls()
    for _ in range(600):  # 10 s in 60 Hz guidance steps, controls held (level flight)
        st = plant.step(ctl, 2)
    assert st.x_m > 150.0
    assert st.z_m == pytest.approx(60.0, abs=3.0)  # trimmed level flight: z is the ENU height
    # h-agl is over the ground set at the start of the last guidance step (1/60 s behind)
    ground = plant.get_property("position/terrain-elevation-asl-ft") * 0.3048
    assert ground == pytest.approx(0.1 * st.x_m, abs=0.1 * 17.0 / 60.0 + 0.01)
    assert st.alt_agl_m == pytest.approx(st.z_m - ground, abs=0.01)
    with pytest.raises(ValueError, match="above 1 m over the ground"):
        plant.reset(100.0, 0.0, 10.0, 0.0, 17.0)  # the ground is 10 m up there

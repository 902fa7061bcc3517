"""Python side of the localizer: settings from the amcl-named YAML, bindings, tracker."""

import math

import numpy as np
import pytest

from rl2 import _core
from rl2.nav.localization import Tracker, load_settings, settings_from_dict
from rl2.sim.world import World


def test_config_loads_and_maps_amcl_names():
    s = load_settings()
    assert s.laser_max_beams == 60 and s.odom.alpha1 == pytest.approx(0.1) and s.laser.sigma_hit == pytest.approx(0.15)
    d = settings_from_dict({"odom_alpha3": 0.3, "laser_z_hit": 0.9, "transform_tolerance": 0.2})
    assert d.odom.alpha3 == pytest.approx(0.3) and d.laser.z_hit == pytest.approx(0.9)
    b = settings_from_dict({"do_beamskip": True, "beam_skip_distance": 0.4})
    assert b.do_beamskip and b.beam_skip_distance == pytest.approx(0.4) and not d.do_beamskip
    assert d.recovery_per_beam and not settings_from_dict({"recovery_per_beam": False}).recovery_per_beam
    defaults = _core.ParticleFilterSettings()  # amcl's defaults
    assert (defaults.min_particles, defaults.max_particles, defaults.laser_max_beams) == (100, 5000, 30)
    assert defaults.update_min_a == pytest.approx(math.pi / 6) and defaults.odom.alpha1 == pytest.approx(0.2)


@pytest.mark.parametrize("bad,msg", [({"odom_alphaX": 1}, "unknown localizer parameter"),
                                     ({"max_particles": 10}, "max_particles"),
                                     ({"kld_err": 0}, "kld_err"),
                                     ({"laser_sigma_hit": -1}, "sigma_hit"),
                                     ({"do_beamskip": "yes"}, "do_beamskip"),
                                     ({"recovery_per_beam": "maybe"}, "recovery_per_beam"),
                                     ({"beam_skip_threshold": 2.0}, "beam_skip_threshold")])
def test_bad_settings(bad, msg):
    with pytest.raises(ValueError, match=msg):
        settings_from_dict(bad)


def test_tracker_follows_robot_and_bad_poses_are_rejected():
    w = World.from_scenario("supermarket", pedestrians=0, seed=1)
    tr = Tracker(w)
    for _ in range(100):
        w.step([[0.4, 0.05]])
        tr.update()
    assert tr.error() < 0.15
    assert 0.5 < tr.pf.match_score <= 1.0
    cov = tr.pf.covariance
    assert cov.shape == (3, 3) and np.allclose(cov, cov.T) and np.all(np.diag(cov) >= 0)
    with pytest.raises(ValueError, match="inside an obstacle"):
        tr.pf.set_pose((4.5, 12.0, 0.0), np.eye(3) * 0.1)
    with pytest.raises(ValueError, match="outside the map"):
        tr.pf.set_pose((-3.0, 1.0, 0.0), np.eye(3) * 0.1)
    with pytest.raises(ValueError, match="not finite"):
        tr.pf.update((math.nan, 0.0, 0.0), w.scans[0])


def test_likelihoods_are_per_pose():
    w = World.from_scenario("corridor", pedestrians=0, seed=1)
    pf = _core.ParticleFilter(w.scenario.grid, load_settings())
    t = w.true_poses[0]
    L = pf.likelihoods(np.array([t, t + [0.3, 0, 0], t + [0, 0.3, 0]]), w.scans[0])
    assert L[0] > L[1] and L[0] > L[2]

"""The single-origin MSD check on hand-built trajectories with known displacements."""

import numpy as np
import pandas as pd
import pytest

from analysis.report.zone_check import (aged_origins, caged_by_single_origins, run_check,
                                        single_origin_msd)


def test_a_uniform_drift_is_removed_and_a_rattling_disk_is_not():
    # 3 disks, 5 frames: every disk drifts 0.5 a frame in x (the pack moving whole);
    # disk 0 also jumps +1 in y from frame 2 on. Over lag 2 from origin 0 disk 0 is 1
    # away in y, the mean displacement (0, 1/3) comes off: residuals 2/3, -1/3, -1/3,
    # mean square (4/9 + 1/9 + 1/9) / 3 = 2/9. From origin 2 nothing but the drift.
    frames = np.arange(5)
    xy = np.zeros((5, 3, 2))
    xy[:, :, 0] = 0.5 * frames[:, None]
    xy[2:, 0, 1] = 1.0
    assert single_origin_msd(xy, np.array([0, 2]), 2) == pytest.approx([2 / 9, 0.0])


def test_a_random_walk_spreads_as_its_lag():
    # 2000 independent unit-variance steps per axis per frame: MSD(lag) = 2 lag (2D),
    # to about 2 sqrt(2 / 2000) relative (chi^2 of 4000 terms).
    rng = np.random.default_rng(1)
    xy = np.cumsum(rng.normal(size=(60, 2000, 2)), axis=0)
    assert single_origin_msd(xy, np.array([5, 20]), 25) == pytest.approx([50, 50], rel=0.07)


def test_origins_lie_in_the_aged_half_and_end_inside_the_run():
    origins = aged_origins(500, 100)
    assert origins[0] == 250 and origins[-1] == 399 and origins.size == 8
    assert aged_origins(150, 100).size == 0
    with pytest.raises(ValueError, match="passes the run's 500 frames"):
        single_origin_msd(np.zeros((500, 2, 2)), np.array([400]), 100)


def test_a_frozen_pack_is_caged_and_a_walker_is_not():
    # A random walk of unit steps: MSD(100) = 200 cm^2, growth slope 1; disks that only
    # rattle (independent offsets of 1e-3 cm about fixed sites): MSD 2e-6, slope ~0.
    rng = np.random.default_rng(2)
    walk = np.cumsum(rng.normal(size=(400, 500, 2)), axis=0)
    frozen = rng.normal(scale=1e-3, size=(400, 500, 2))
    rows = pd.DataFrame([run_check(walk, 100), run_check(frozen, 100)]).assign(tmsd_cage=0.01)
    assert rows["single_origin_slope"].tolist() == pytest.approx([1.0, 0.0], abs=0.1)
    assert rows["single_origin_median"][0] == pytest.approx(200, rel=0.1)
    assert caged_by_single_origins(rows, 0.2).tolist() == [False, True]
    short = run_check(walk[:150], 100)
    assert short["origins"] == 0 and np.isnan(short["single_origin_slope"])

"""The observables' protocol (analysis.dynamics.observables): every pass, declaration,
relaxation time, figure style and config choice comes from the one list, and adding an
observable is one class (docs/code-layout.md, "Adding an observable")."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis.common.declarations import by_name
from analysis.dynamics import observables, outputs
from analysis.report.figures.style import TAU_STYLES
from shear_workflow import configuration

ROOT = Path(__file__).resolve().parents[2]


def test_the_list_gives_every_declaration_and_time():
    declared = by_name(outputs.DYNAMICS_NC)
    for observable in observables.OBSERVABLES:
        for quantity in observable.declarations():
            assert declared[quantity.name] == quantity
        assert observable.weights in declared
    assert outputs.TAUS == ("tau_cont", "tau_vor", "tau_qs", "tau_tmsd")  # the summary's order
    assert set(TAU_STYLES) == set(outputs.TAUS)
    until = configuration.load_schema()["properties"]["extension"]["properties"]["until"]
    assert until["items"]["enum"] == ["steady", *outputs.TAUS]
    assert "x-and-relaxation-times" not in until["items"]


def test_the_pair_sums_are_those_a_period_grid_stores():
    """The names of traj.nc's stored sums (short_<name>, tail_<name>) on a grid."""
    assert list(observables.PAIR_SUMS) == ["origins", "same_set", "hits", "q2", "tmsd", "rmsd"]
    per_lag = [n for n, s in observables.PAIR_SUMS.items() if s.per == "lag"]
    assert per_lag == ["origins", "same_set", "q2"]


def test_frame_pairs_compute_what_they_share_once():
    xy0, xy = np.zeros((3, 2)), np.array([[3.0, 4.0], [0.0, 0.0], [1.0, 0.0]])
    labels0, labels = np.array([1, 2, 3], np.uint64), np.array([1, 5, 3], np.uint64)
    pairs = observables.FramePairs([(xy0, np.zeros(3), labels0)], xy, np.array([1.0, 0, 2]),
                                   labels, overlap_a=1.5)
    assert pairs.d2.tolist() == [[25.0, 0.0, 1.0]]
    assert pairs.d2 is pairs.d2                          # cached: tmsd and overlap share it
    assert pairs.dr2.tolist() == [[1.0, 0.0, 4.0]]
    assert pairs.same_label.tolist() == [[True, False, True]]
    overlap = observables.SelfOverlap().pair_values(pairs)
    assert overlap["hits"].tolist() == [[False, True, True]] and overlap["q2"].tolist() == [4]
    assert observables.VoronoiPersistence().pair_values(pairs)["same_set"].tolist() == [2]


# -- the recipe, followed on a copy of the library: one class, nothing else touched

ROTOR_CLASS = '''

class RotationalOverlap(Observable):
    """Q_rot(t): the fraction of disks turned by less than 1 rad since the origin."""

    curve = Quantity("q_rot", "1", "rotational overlap: fraction turned by less than "
                     "1 rad", ("t",))
    tau = RelaxationTime("tau_rot", "time at which q_rot first falls to 1/e", E_FOLD,
                         False, "orange", "v", r"$\\tau_{\\rm rot}$")
    pair_sums = {"turned": PairSum("block", np.int64)}

    def exact(self, run):
        return {"q_rot_block": self_overlap(run.rotation[:, :, None], 1.0, run.blocks)[0]}

    def pair_values(self, pairs):
        return {"turned": pairs.dr2 < 1.0}

    def streamed(self, run):
        return {"q_rot_block": run.sums["turned"] / run.per_block}
'''

PROBE = '''
import json, sys
from pathlib import Path
import numpy as np
import analysis
from analysis.dynamics import outputs, streaming
from analysis.dynamics.exact import dynamics_dataset
from analysis.dynamics.scalars import dynamics_scalars
from analysis.report.figures.style import TAU_STYLES
from shear_workflow import configuration
from test_dynamics import _grid, make_run

T, side = 40, 6
x = np.broadcast_to(_grid(side, 1.2, 1.0), (T, side * side, 2)).copy()
rotation = 0.095 * np.arange(T)[:, None] * np.ones(side * side)   # a ballistic rotor
traj, contacts = make_run(x, rotation, size=9.0)
out = Path(sys.argv[1])
traj.to_netcdf(out / "traj.nc")
contacts.to_netcdf(out / "cycle_contacts.nc")
exact = dynamics_dataset(traj, contacts)
banded = streaming.streamed_dynamics_dataset(out / "traj.nc", out / "cycle_contacts.nc")
until = configuration.load_schema()["properties"]["extension"]["properties"]["until"]
print(json.dumps({
    "library": analysis.__file__,
    "exact": dynamics_scalars(exact, n_boot=20)["tau_rot"],
    "banded": dynamics_scalars(banded, n_boot=20)["tau_rot"],
    "curve": exact["q_rot"].values[:13].tolist(),
    "declared": [q.name for q in outputs.DYNAMICS_NC if q.name.startswith("q_rot")],
    "summary": [q.name for q in outputs.SCALARS if q.name.startswith("tau_rot")],
    "styled": "tau_rot" in TAU_STYLES,
    "until": until["items"]["enum"],
}))
'''


def added_observable(tree: Path) -> None:
    """The recipe's one step on the copy: the class, and its place in the list."""
    path = tree / "analysis" / "dynamics" / "observables.py"
    text = path.read_text()
    marker = "\n\n# The order is that of the relaxation times"
    listed = "SelfOverlap(), TRANSLATIONAL_MSD, ROTATIONAL_MSD)"
    assert marker in text and listed in text
    text = text.replace(marker, ROTOR_CLASS + marker).replace(
        listed, listed[:-1] + ",\n    RotationalOverlap())")
    path.write_text(text)


def test_an_observable_added_as_one_class_reaches_every_pass_and_reader(tmp_path):
    """A ballistic rotor (every disk turns 0.095 rad a cycle) has Q_rot = 1 up to lag
    10 (0.95 rad) and 0 from lag 11: tau_rot = 10 + (1 - 1/e) by the linear
    interpolation of the crossing, in the exact pass and on the banded grid (its
    lags below 2 m = 32 are every lag), and the new time is a summary column, a
    figure style and a config choice with no other file edited."""
    tree = tmp_path / "tree"
    shutil.copytree(ROOT / "analysis", tree / "analysis",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "workflow" / "lib", tree / "workflow" / "lib",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "workflow" / "schemas", tree / "workflow" / "schemas")
    added_observable(tree)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(tree), str(tree / "workflow" / "lib"), str(Path(__file__).parent)]))
    done = subprocess.run([sys.executable, "-c", PROBE, str(tmp_path)], env=env,
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout.splitlines()[-1])
    assert found["library"].startswith(str(tree))           # the copy ran, not this tree
    assert found["curve"] == [1.0] * 11 + [0.0] * 2
    assert found["exact"] == pytest.approx(10 + (1 - np.exp(-1)), abs=1e-12)
    assert found["banded"] == pytest.approx(found["exact"], abs=1e-12)
    assert found["declared"] == ["q_rot", "q_rot_block"]
    assert found["summary"] == ["tau_rot", "tau_rot_lo", "tau_rot_hi", "tau_rot_censored"]
    assert found["styled"] and found["until"][-1] == "tau_rot"

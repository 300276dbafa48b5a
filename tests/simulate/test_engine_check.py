"""The engine found is checked before any job runs: a missing executable or a LAMMPS
without the packages the templates use is refused with a message that names it."""

import shutil

import pytest

from analysis.simulate.engines import EngineError, lammps, liggghts, shared


def fake_lammps(tmp_path, packages, version="29 Sep 2021 - Update 2", python_ok=True):
    """An executable whose -h prints a LAMMPS help with ``packages``; run on an input,
    it fails as LAMMPS does when its embedded Python lacks a module (unless
    ``python_ok``)."""
    exe = tmp_path / "lmp_fake"
    fail = ("" if python_ok else "if [ \"$1\" = -in ]; then echo \"ModuleNotFoundError: No "
            "module named 'lammps'\" >&2; exit 1; fi\n")
    exe.write_text("#!/bin/sh\n" + fail + "cat <<'EOF'\n\nLarge-scale Atomic/Molecular Massively "
                   f"Parallel Simulator - {version}\n\nInstalled packages:\n\n"
                   f"{' '.join(packages)}\n\nList of individual style options\nEOF\n")
    exe.chmod(0o755)
    return str(exe)


def test_a_lammps_without_python_is_refused_naming_what_it_lacks(tmp_path, monkeypatch):
    monkeypatch.setattr(lammps, "BINARY", fake_lammps(tmp_path, ["GRANULAR", "RIGID"]))
    with pytest.raises(EngineError, match=r"lmp_fake lacks the package\(s\) PYTHON that "
                                          r"the templates use \(it has: GRANULAR RIGID\)"):
        lammps.check_installation()


def test_an_embedded_python_without_lammps_is_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(lammps, "BINARY", fake_lammps(tmp_path, lammps.REQUIRED_PACKAGES,
                                                      python_ok=False))
    with pytest.raises(EngineError, match=r"embedded Python cannot import numpy and the "
                                          r"lammps module, .*No module named 'lammps'.*"
                                          r"python3-lammps"):
        lammps.check_installation()


def test_another_version_is_a_warning(tmp_path, monkeypatch):
    monkeypatch.setattr(lammps, "BINARY",
                        fake_lammps(tmp_path, lammps.REQUIRED_PACKAGES, "2 Aug 2023"))
    (warning,) = lammps.check_installation()
    assert "is 2 Aug 2023; the workflow was measured with 29 Sep 2021" in warning


@pytest.mark.parametrize("engine, variable", [(lammps, "SHEAR_LAMMPS"),
                                              (liggghts, "SHEAR_LIGGGHTS")])
def test_a_missing_executable_names_the_variable(engine, variable, monkeypatch):
    monkeypatch.setattr(engine, "BINARY", "no-such-engine")
    with pytest.raises(EngineError, match=rf"no executable 'no-such-engine' on PATH .*"
                                          rf"{variable}"):
        engine.check_installation()


@pytest.mark.skipif(shutil.which("lmp") is None, reason="the LAMMPS binary is not installed")
@pytest.mark.engine
def test_debians_lammps_passes():
    assert lammps.check_installation() == []


def test_one_rank_runs_as_a_singleton_outside_any_srun_step(monkeypatch):
    # A SLURM group job's analysis runs in an srun step; a one-rank `lmp` started
    # with that step's variables tried to join its PMI and printed nothing, so the
    # installation check found no packages (tests/workflow/test_slurm.py).
    for name in ("SLURM_STEP_ID", "SLURM_JOB_ID", "PMIX_RANK", "PMI_FD", "OMPI_MCA_x"):
        monkeypatch.setenv(name, "1")
    monkeypatch.setenv("PYTHONPATH", "/caller")
    one = shared.engine_env()
    assert not [k for k in one if k.startswith(("SLURM_", "PMIX_", "PMI_", "OMPI_"))]
    assert "PYTHONPATH" not in one and one["OMP_NUM_THREADS"] == "1"
    several = shared.engine_env(ranks=4)  # srun, their launcher, needs the allocation
    assert several["SLURM_JOB_ID"] == "1" and several["PMIX_RANK"] == "1"
    assert "PYTHONPATH" not in several

"""shear-check: a config's errors named with their file and line before Snakemake
reads the file (its own message for YAML syntax names neither)."""

from analysis.simulate.engines import lammps, liggghts
from shear_workflow import check
from conftest import TINY


def test_a_good_config_says_what_it_plans(capsys):
    assert check.main([str(TINY)]) == 0
    assert capsys.readouterr().out == (f"{TINY}: scene tiny on lammps: 3 runs, mu 0 to 1, "
                                       "10 cycles at most\n")


def test_a_tab_a_repeated_key_and_a_bad_value_are_named_with_file_and_line(tmp_path, capsys):
    tab = tmp_path / "tab.yaml"
    tab.write_text("scene: mine\nsweep:\n\tmu: [0]\n")
    twice = tmp_path / "twice.yaml"
    twice.write_text("scene: mine\nscene: yours\n")
    bad = tmp_path / "bad.yaml"
    bad.write_text(TINY.read_text().replace("n_mobile: 200", "n_mobile: -3"))
    assert check.main([str(tab), str(twice), str(bad), str(TINY)]) == 2
    said = capsys.readouterr()
    assert f"{tab}, line 3, column 1: found character '\\t'" in said.err
    assert f"{twice}, line 2, column 1: the key 'scene' is given twice" in said.err
    assert f"{bad}: config error at model.n_mobile" in said.err
    assert said.out.startswith(f"{TINY}: scene tiny")  # the good file is still checked



def test_engines_a_missing_liggghts_is_a_note(monkeypatch, capsys):
    monkeypatch.setattr(lammps, "check_installation", lambda: [])
    monkeypatch.setattr(lammps, "BINARY", "sh")  # any executable on PATH
    monkeypatch.setattr(liggghts, "BINARY", "/site/none/liggghts")
    assert check.main(["--engines"]) == 0
    out = capsys.readouterr().out
    assert "lammps: /" in out and "/sh passes" in out
    assert ("liggghts: note: LIGGGHTS: no executable '/site/none/liggghts'" in out
            and "only scenes with engine: liggghts need it" in out)


def test_engines_lammps_must_pass(monkeypatch, capsys):
    monkeypatch.setattr(lammps, "BINARY", "/site/none/lmp")
    assert check.main(["--engines"]) == 2
    assert "lammps: error: LAMMPS: no executable '/site/none/lmp'" in capsys.readouterr().out

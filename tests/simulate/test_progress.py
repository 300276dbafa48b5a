"""Progress records and the status table, on hand-made records."""

import math

import pytest

from analysis.simulate.progress import STALE_SECONDS, progress_record, progress_table, run_state


def record(state="running", now=1000.0, **kw):
    args = dict(cycles_done=30.0, cycles_planned=100, chunk=1, chunk_start_cycle=20.0,
                chunk_started_at=now - 360.0, now=now, state=state, host="h", pid=1)
    args.update(kw)
    return progress_record(**args)


def test_rate_and_eta_come_from_the_running_chunk():
    r = record()
    assert r["cycles_per_hour"] == pytest.approx(10 / 360 * 3600)  # 10 cycles in 6 min
    assert r["eta_seconds"] == pytest.approx(70 / 100 * 3600)
    assert record(cycles_done=20.0)["eta_seconds"] == math.inf  # no rate yet
    assert record(cycles_done=100.0)["eta_seconds"] == 0.0


def test_unknown_state_is_refused():
    with pytest.raises(ValueError, match="state must be one of"):
        record(state="sleeping")


@pytest.mark.parametrize("rec, finished, alive, age, expected", [
    (None, False, None, 0, "waiting"),
    (None, True, None, 0, "done"),
    ("running", True, None, 0, "done"),
    ("running", False, True, 10 * STALE_SECONDS, "running"),  # alive beats an old heartbeat
    ("running", False, False, 0, "killed"),                    # its process is gone
    ("running", False, None, 0, "running"),                    # other host, fresh
    ("running", False, None, 2 * STALE_SECONDS, "killed"),     # other host, stale
    ("done", False, None, 0, "between"),                       # between jobs
    ("failed", False, None, 0, "failed"),
])
def test_run_state(rec, finished, alive, age, expected):
    r = None if rec is None else record(state=rec, now=1000.0)
    assert run_state(r, finished, now=1000.0 + age, alive=lambda _: alive) == expected


def test_table_lists_every_run_and_counts_states():
    rows = [dict(record(), mu="0.1", seed=1, state="running"),
            dict(mu="1.0", seed=1, state="waiting", cycles_planned=100),
            dict(mu="0", seed=2, state="done", cycles_done=100.0, cycles_planned=100)]
    text = progress_table(rows)
    lines = text.splitlines()
    assert len(lines) == 2 + 3 + 2
    assert "running" in lines[2] and "30.0/100" in lines[2] and "0:42:00" in lines[2]
    assert lines[-2] == "done: 1  running: 1  waiting: 1  failed: 0"
    # 170 cycles left at the one running run's 100 cycles/h
    assert lines[-1] == "scene: 130 of 300 cycles (43.3%), 1 running at 100 cycles/h in all: ETA 1:42:00"


def test_a_run_whose_chunk_just_started_counts_at_the_others_rate():
    rows = [dict(record(), mu="0.1", seed=1, state="running"),
            dict(record(cycles_done=20.0), mu="0.2", seed=2, state="running"),
            dict(mu="1.0", seed=1, state="waiting", cycles_planned=100)]
    assert rows[1]["cycles_per_hour"] == 0.0
    # 250 cycles left at two runs of 100 cycles/h: 1.25 h, not the 2.5 h of one
    assert progress_table(rows).splitlines()[-1] == (
        "scene: 50 of 300 cycles (16.7%), 2 running at 200 cycles/h in all: ETA 1:15:00")


def test_a_run_between_jobs_is_counted_and_the_total_has_no_eta_while_none_runs():
    rows = [dict(mu="0.1", seed=1, state="between", cycles_done=40.0, cycles_planned=100),
            dict(mu="1.0", seed=1, state="waiting", cycles_planned=100)]
    lines = progress_table(rows).splitlines()
    assert lines[-2] == "done: 0  running: 0  between: 1  waiting: 1  failed: 0"
    assert lines[-1] == "scene: 40 of 200 cycles (20.0%)"


def test_status_takes_a_configfile_and_refuses_a_missing_results_folder(tmp_path, capsys):
    from shear_workflow import status
    from conftest import TINY
    assert status.main(["--configfile", str(TINY), "--results", str(tmp_path)]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "scene: 0 of 30 cycles (0.0%)"
    assert status.main([str(TINY), "--results", str(tmp_path / "nowhere")]) == 2
    assert "nowhere: no such results folder" in capsys.readouterr().err


def test_status_survives_a_closed_pipe(tmp_path):
    """`| head -1` closes the pipe after one line; a table larger than the pipe's
    buffer (1500 runs, about 120 kB) is still being written then."""
    import json
    import subprocess
    import sys
    from shear_workflow import configuration
    from conftest import TINY
    cfg, _ = configuration.load(TINY)
    cfg["sweep"]["mu"] = [round(0.001 * k, 3) for k in range(1500)]
    many = tmp_path / "many.yaml"
    many.write_text(json.dumps(cfg))
    proc = subprocess.run(f"{sys.executable} -m shear_workflow.status {many} --results "
                          f"{tmp_path} | head -1", shell=True, capture_output=True, text=True)
    assert proc.stdout.split() == ["mu", "seed", "state", "cycles", "done", "cyc/h", "ETA"]
    assert "Traceback" not in proc.stderr, proc.stderr


def test_a_long_eta_reads_in_days():
    # A paper run: 424 days to go printed as 10176:00:00 before.
    row = dict(record(), mu="0.3", seed=1, state="running", eta_seconds=424 * 86400 + 3723)
    assert "424d 1:02:03" in progress_table([row]).splitlines()[2]


def test_status_json_lists_every_run(tmp_path, capsys):
    import json

    from shear_workflow import status
    from conftest import TINY
    assert status.main([str(TINY), "--results", str(tmp_path), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [(r["mu"], r["seed"], r["state"]) for r in rows] == [
        ("0", 1, "waiting"), ("0.1", 1, "waiting"), ("1.0", 1, "waiting")]

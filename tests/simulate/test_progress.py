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
    ("running", False, False, 0, "failed"),                    # its process is gone
    ("running", False, None, 0, "running"),                    # other host, fresh
    ("running", False, None, 2 * STALE_SECONDS, "failed"),     # other host, stale
    ("done", False, None, 0, "waiting"),                       # between chunks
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
    assert len(lines) == 2 + 3 + 1
    assert "running" in lines[2] and "30.0/100" in lines[2] and "0:42:00" in lines[2]
    assert lines[-1] == "done: 1  running: 1  waiting: 1  failed: 0"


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

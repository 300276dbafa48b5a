"""Where a long run is: the small progress record each running simulation keeps, and
the table over a scene's runs.

A record is written by the chunk that is running (from the engine's log, every few
seconds) and when a chunk ends. A record that still says "running" belongs to a job
that was killed (SIGKILL, node lost, time limit) when its process is gone (checked on
the host that wrote it) or, seen from another host, when its heartbeat is older than
``STALE_SECONDS``: it is reported as "killed", with the cycle it had reached (the same
command resumes it); "failed" is a chunk whose engine ended in an error. A job
stopped by SIGTERM (Ctrl-C in Snakemake, a scheduler's cancel) says "stopped". A run
whose last record is a finished chunk is "between" jobs: its next engine job has not
started (the scheduler runs other runs' jobs first); "waiting" has not started at all.
"""

import math

STALE_SECONDS = 120.0
STATES = ("done", "running", "waiting", "failed", "stopped")  # of a record
TABLE_STATES = ("done", "running", "between", "waiting", "killed", "failed", "stopped")
RARE_STATES = ("between", "killed", "stopped")  # counted only where there are some


def progress_record(*, cycles_done: float, cycles_planned: int, chunk: int,
                    chunk_start_cycle: float, chunk_started_at: float, now: float,
                    state: str, host: str, pid: int, message: str = "") -> dict:
    """The JSON-ready progress of one run.

    The rate is measured over the running chunk only (cycles since it started over
    the wall time since it started), so it reflects the current machine and ranks.
    """
    if state not in STATES:
        raise ValueError(f"state must be one of {STATES}, got {state!r}")
    elapsed = max(now - chunk_started_at, 1e-9)
    rate = (cycles_done - chunk_start_cycle) / elapsed * 3600.0
    remaining = cycles_planned - cycles_done
    eta = remaining / rate * 3600.0 if rate > 0 else math.inf
    return {
        "state": state, "cycles_done": cycles_done, "cycles_planned": cycles_planned,
        "chunk": chunk, "cycles_per_hour": rate,
        "eta_seconds": eta if remaining > 0 else 0.0, "updated_at": now,
        "host": host, "pid": pid, "message": message,
    }


def run_state(record: dict | None, finished: bool, now: float, alive=None,
              stale_seconds: float = STALE_SECONDS) -> str:
    """done / running / between / waiting / killed / failed / stopped for the table.

    ``finished``: the run's last chunk has completed (it left its record).
    ``alive(record)``: True or False when the writing process can be checked (same
    host), None when it cannot; then the heartbeat's age decides.
    """
    if finished:
        return "done"
    if record is None:
        return "waiting"
    if record["state"] == "running":
        known = alive(record) if alive else None
        if known is False or (known is None and now - record["updated_at"] > stale_seconds):
            return "killed"
    if record["state"] == "done":  # a chunk finished and the next has not started
        return "between"
    return record["state"]


def _duration(seconds) -> str:
    """h:mm:ss, with days in front from a day on (a paper run's ETA is months)."""
    if seconds is None or not math.isfinite(seconds):
        return "-"
    days, rest = divmod(int(seconds), 86400)
    hours, rest = divmod(rest, 3600)
    clock = f"{hours}:{rest // 60:02d}:{rest % 60:02d}"
    return f"{days}d {clock}" if days else clock


def progress_table(rows: list[dict]) -> str:
    """Plain-text table; each row has mu, seed, state, cycles_done, cycles_planned,
    cycles_per_hour, eta_seconds (missing values print as '-')."""
    header = (f"{'mu':>10} {'seed':>5} {'state':>8} {'cycles':>17} {'done':>6} {'cyc/h':>9} "
              f"{'ETA':>13}")
    lines = [header, "-" * len(header)]
    for row in rows:
        done, planned = row.get("cycles_done", 0.0), row["cycles_planned"]
        rate = row.get("cycles_per_hour")
        eta = row.get("eta_seconds") if row["state"] == "running" else (
            0.0 if row["state"] == "done" else math.inf)
        lines.append(
            f"{row['mu']:>10} {row['seed']:>5} {row['state']:>8} "
            f"{done:>8.1f}/{planned:<8d} {done / planned:>6.1%} "
            f"{(f'{rate:.0f}' if rate else '-'):>9} {_duration(eta):>13}")
    counts = {s: sum(r["state"] == s for r in rows) for s in TABLE_STATES}
    counts = {s: n for s, n in counts.items() if n or s not in RARE_STATES}
    lines.append("  ".join(f"{s}: {n}" for s, n in counts.items()))
    lines.append(total_line(scene_total(rows)))
    return "\n".join(lines)


def scene_total(rows: list[dict]) -> dict:
    """The scene's cycles done and planned, and its ETA: the cycles left over the
    summed rate of the runs running now (so it assumes as many run side by side until
    the end; None while none has a rate yet).

    A run whose chunk has just started has no rate yet (no cycle since its start): it
    counts at the mean rate of the others, not at zero, which halved the rate of a
    2-core scene for the first seconds of every chunk (the headline scene, December
    2026: 4,668 cycles/h read against 9,700 made)."""
    done = sum(r.get("cycles_done", 0.0) for r in rows)
    planned = sum(r["cycles_planned"] for r in rows)
    running = [r.get("cycles_per_hour") or 0.0 for r in rows if r["state"] == "running"]
    measured = [rate for rate in running if rate > 0]
    rate = sum(measured) / len(measured) * len(running) if measured else 0.0
    left = planned - done
    eta = 0.0 if left <= 0 else (left / rate * 3600.0 if rate > 0 else None)
    return {"cycles_done": done, "cycles_planned": planned, "cycles_per_hour": rate,
            "running": len(running), "eta_seconds": eta}


def total_line(total: dict) -> str:
    done, planned = total["cycles_done"], total["cycles_planned"]
    line = f"scene: {done:.0f} of {planned} cycles ({done / planned:.1%})"
    if total["running"]:
        line += (f", {total['running']} running at {total['cycles_per_hour']:.0f} cycles/h "
                 f"in all: ETA {_duration(total['eta_seconds'])}")
    return line

"""Validate a config once, at the door, and expand its sweep into runs.

Every problem is reported with the key it concerns and what is allowed, before any
job runs. Defaults live in the schema (workflow/schemas/config.schema.yaml), the
single source of truth that the README's table of keys is written from.
"""

import difflib
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import jsonschema
import yaml

from analysis.protocol import (DT_REFUSE_FRACTION, DT_WARN_FRACTION, RunSpec,
                               hertz_contact_time, protocol_steps, cycle_period)

SCHEMA_PATH = Path(__file__).resolve().parents[1] / "schemas" / "config.schema.yaml"


class ConfigError(ValueError):
    """A config value or key that the workflow cannot run; the message names it."""


@dataclass(frozen=True)
class Run:
    """One simulation of the sweep. ``mu_label`` is mu as written in the config."""

    mu_label: str
    seed: int
    cycles: int

    @property
    def mu(self) -> float:
        return float(self.mu_label)


def load_schema() -> dict:
    return yaml.safe_load(SCHEMA_PATH.read_text())


def _where(path) -> str:
    parts = [f"[{p}]" if isinstance(p, int) else f".{p}" for p in path]
    return "".join(parts).lstrip(".") or "(top level)"


def _describe(error: jsonschema.ValidationError) -> str:
    """One readable sentence for a schema violation, naming the key."""
    where = _where(error.absolute_path)
    if error.validator == "additionalProperties":
        allowed = sorted(error.schema.get("properties", {}))
        extra = sorted(set(error.instance) - set(allowed))
        hints = []
        for key in extra:
            close = difflib.get_close_matches(key, allowed, n=1)
            hints.append(f"'{key}'" + (f" (did you mean '{close[0]}'?)" if close else ""))
        return (f"config error at {where}: unknown key {', '.join(hints)}; "
                f"allowed keys: {', '.join(allowed)}")
    if error.validator == "oneOf" and where == "sweep":
        return ("config error at sweep: give either `mu` and `cycles` (with optional "
                "`seeds`) or a `runs` table {mu: [cycles, ...]}, not both")
    if error.validator == "required":
        return f"config error at {where}: {error.message}"
    schema = error.schema
    allowed = {k: schema[k] for k in ("type", "minimum", "exclusiveMinimum", "maximum",
                                      "exclusiveMaximum", "multipleOf", "enum", "pattern") if k in schema}
    return f"config error at {where}: {error.message} (allowed: {allowed})"


def _fill_defaults(instance: dict, schema: dict) -> dict:
    """Copy of ``instance`` with the schema's defaults filled in, recursively."""
    out = dict(instance)
    for key, sub in schema.get("properties", {}).items():
        if key not in out and "default" in sub:
            out[key] = json.loads(json.dumps(sub["default"]))
        if isinstance(out.get(key), dict) and sub.get("type") == "object":
            out[key] = _fill_defaults(out[key], sub)
    return out


def _check_mu_values(raw: dict) -> None:
    """mu values are numbers >= 0 (a negative one gets its own message rather than
    the schema's generic one). Malformed sweeps are left to the schema."""
    sweep = raw.get("sweep")
    if not isinstance(sweep, dict):
        return
    mus = sweep.get("mu") if isinstance(sweep.get("mu"), list) else []
    runs = sweep.get("runs") if isinstance(sweep.get("runs"), dict) else {}
    labels = [(f"sweep.mu[{k}]", v) for k, v in enumerate(mus)]
    labels += [(f"sweep.runs['{k}']", k) for k in runs]
    for where, value in labels:
        try:
            mu = float(value)
        except (TypeError, ValueError):
            raise ConfigError(f"config error at {where}: {value!r} is not a number; "
                              "friction must be a number >= 0") from None
        if not math.isfinite(mu) or mu < 0:
            raise ConfigError(f"config error at {where}: mu = {value} is not allowed; "
                              "friction must be a finite number >= 0")


def validate(raw: dict) -> tuple[dict, list[str]]:
    """Validate ``raw`` against the schema; return (config with defaults, warnings).

    Raises ConfigError naming the first offending key. Checks beyond the schema: mu
    values are numbers >= 0; the timestep resolves the Hertz contact time at the
    configured pressure, stiffness and masses; the cycle is a whole number of steps
    divisible by 4 and by samples_per_cycle; every run outlasts transient + window.
    """
    if not isinstance(raw, dict):
        raise ConfigError("config error: the config must be a mapping of keys to values")
    schema = load_schema()
    _check_mu_values(raw)
    errors = list(jsonschema.Draft202012Validator(schema).iter_errors(raw))
    if errors:
        # A misspelt key explains most other errors of its block: report it first.
        unknown = [e for e in errors if e.validator == "additionalProperties"]
        raise ConfigError(_describe(unknown[0] if unknown
                                    else jsonschema.exceptions.best_match(errors)))
    cfg = _fill_defaults(raw, schema)
    warnings = _check_timestep(cfg)
    _check_sampling(cfg)
    return cfg, warnings


def _check_timestep(cfg: dict) -> list[str]:
    model, protocol = cfg["model"], cfg["protocol"]
    t_c = hertz_contact_time(protocol["pressure"], model["kn"], model["density"],
                             model["d_small"])
    dt = protocol["timestep"]
    limit, advised = DT_REFUSE_FRACTION * t_c, DT_WARN_FRACTION * t_c
    if dt > limit and not protocol["allow_unstable_timestep"]:
        raise ConfigError(
            f"config error at protocol.timestep: {dt:g} s exceeds the stability limit "
            f"t_c/4 = {limit:.3g} s (Hertz contact time t_c = {t_c:.3g} s at pressure "
            f"{protocol['pressure']:g}, kn {model['kn']:g}, smallest disk mass); "
            f"use <= {limit:.3g} s (<= {advised:.3g} s advised), or set "
            "protocol.allow_unstable_timestep: true to study the instability")
    if dt > advised:
        steps = round(1 / DT_WARN_FRACTION)
        return [f"protocol.timestep {dt:g} s is above t_c/{steps} = {advised:.3g} s "
                f"(t_c = {t_c:.3g} s): contacts are resolved by fewer than {steps} steps, "
                "where the speed-against-error study saw observables shift; the "
                f"stability limit is t_c/4 = {limit:.3g} s"]
    return []


def _check_sampling(cfg: dict) -> None:
    protocol, sampling = cfg["protocol"], cfg["sampling"]
    try:
        protocol_steps(cycle_period(protocol["strain_amplitude"], protocol["strain_rate"]),
                       protocol["timestep"], sampling["samples_per_cycle"])
    except ValueError as err:
        raise ConfigError(f"config error at protocol.timestep / protocol.strain_rate / "
                          f"sampling.samples_per_cycle: {err}") from None
    for run in expand_runs(cfg):
        needed = sampling["transient_cycles"] + sampling["window_cycles"]
        if run.cycles < needed:
            raise ConfigError(
                f"config error at sweep: the run mu={run.mu_label} seed={run.seed} has "
                f"{run.cycles} cycles, fewer than sampling.transient_cycles + "
                f"sampling.window_cycles = {needed}")


def mu_label(value) -> str:
    """mu as written: a string verbatim, a number in Python's shortest spelling."""
    return value if isinstance(value, str) else repr(value)


def expand_runs(cfg: dict) -> list[Run]:
    """Every run of the sweep, in config order."""
    sweep = cfg["sweep"]
    if "runs" in sweep:
        runs, seed = [], sweep.get("first_seed", 1)
        for label, cycle_list in sweep["runs"].items():
            for cycles in cycle_list:
                runs.append(Run(mu_label(label), seed, cycles))
                seed += 1
        return runs
    return [Run(mu_label(mu), seed, sweep["cycles"])
            for mu in sweep["mu"] for seed in sweep.get("seeds", [1])]


def run_spec(cfg: dict, run: Run) -> RunSpec:
    model, protocol, sampling, execution = (cfg[k] for k in
                                            ("model", "protocol", "sampling", "execution"))
    return RunSpec(
        mu=run.mu, seed=run.seed, cycles=run.cycles,
        n_mobile=model["n_mobile"], d_small=model["d_small"], d_big=model["d_big"],
        small_fraction=model["small_fraction"], density=model["density"],
        kn=model["kn"], gamma_n=model["gamma_n"],
        pressure=protocol["pressure"], strain_amplitude=protocol["strain_amplitude"],
        strain_rate=protocol["strain_rate"], timestep=protocol["timestep"],
        compaction_time=protocol["compaction_time"], settle_time=protocol["settle_time"],
        compaction_mu=protocol["compaction_mu"], spin=protocol["spin"],
        transient_cycles=sampling["transient_cycles"],
        window_cycles=sampling["window_cycles"],
        samples_per_cycle=sampling["samples_per_cycle"],
        chunk_cycles=execution["chunk_cycles"], ranks=execution["ranks"],
    )


def config_sha256(cfg: dict) -> str:
    """Hash of the validated config (defaults filled), independent of key order."""
    return hashlib.sha256(json.dumps(cfg, sort_keys=True).encode()).hexdigest()


def load(path) -> tuple[dict, list[str]]:
    """Read and validate a YAML config file; errors name the file too."""
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise ConfigError(f"{path}: not valid YAML: {err}") from None
    try:
        return validate(raw)
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from None

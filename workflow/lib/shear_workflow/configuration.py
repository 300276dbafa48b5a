"""Validate a config once, at the door, and expand its sweep into runs.

Every problem is reported with the key it concerns and what is allowed, before any
job runs. Defaults live in the schema (workflow/schemas/config.schema.yaml), the
single source of truth that docs/config.md's table of keys is written from.
"""

import copy
import difflib
import functools
import hashlib
import json
import math
import re
import warnings as warnings_module
from dataclasses import dataclass
from pathlib import Path

import jsonschema
import yaml

from analysis import dynamics
from analysis.simulate import (DT_REFUSE_FRACTION, DT_WARN_FRACTION, RunSpec, build_scene,
                               cycle_period, hertz_contact_time, place_window,
                               protocol_steps)

SCHEMA_PATH = Path(__file__).resolve().parents[2] / "schemas" / "config.schema.yaml"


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
    return copy.deepcopy(_schema())


@functools.lru_cache(maxsize=1)
def _schema() -> dict:
    """The schema, read once (validate runs for every scene and every job); never
    modified after. An enum marked ``x-and-relaxation-times`` gets the relaxation times
    of the dynamics' observables (``analysis.dynamics.TAUS``) appended, so that a new
    observable's time is a choice of the config without an edit here."""
    schema = yaml.safe_load(SCHEMA_PATH.read_text())
    _with_relaxation_times(schema)
    return schema


def _with_relaxation_times(node) -> None:
    if isinstance(node, dict):
        if node.pop("x-and-relaxation-times", False):
            node["enum"] = [*node["enum"], *dynamics.TAUS]
        for value in node.values():
            _with_relaxation_times(value)
    elif isinstance(node, list):
        for value in node:
            _with_relaxation_times(value)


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
    allowed = allowed_words(error.schema)
    return f"config error at {where}: {error.message}" + (f"; allowed: {allowed}" if allowed else "")


_KINDS = {"integer": "an integer", "number": "a number", "string": "a string",
          "boolean": "true or false", "array": "a list", "object": "a mapping of keys",
          "null": "empty (null)"}


def _num(value) -> str:
    return str(int(value)) if float(value).is_integer() and abs(value) < 1e15 else f"{value:g}"


def allowed_words(schema: dict) -> str:
    """What a schema node allows, in words: 'an integer from 20 to 10000000',
    'a number > 0', 'one of end, start', ..."""
    if "enum" in schema:
        return "one of " + ", ".join(map(str, schema["enum"]))
    kinds = schema.get("type")
    kinds = [kinds] if isinstance(kinds, str) else list(kinds or [])
    words = " or ".join(_KINDS.get(k, k) for k in kinds)
    low = (f">= {_num(schema['minimum'])}" if "minimum" in schema else
           f"> {_num(schema['exclusiveMinimum'])}" if "exclusiveMinimum" in schema else None)
    high = (f"<= {_num(schema['maximum'])}" if "maximum" in schema else
            f"< {_num(schema['exclusiveMaximum'])}" if "exclusiveMaximum" in schema else None)
    if "minimum" in schema and "maximum" in schema:
        words += f" from {_num(schema['minimum'])} to {_num(schema['maximum'])}"
    else:
        words += "".join(f" {bound}" for bound in (low, high) if bound)
    if "multipleOf" in schema:
        words += f", a multiple of {_num(schema['multipleOf'])}"
    if "pattern" in schema:
        words += f" matching {schema['pattern']}"
    return words.strip()


# YAML 1.2's spellings of a boolean, as `--config 'sampling={keep_dumps: true}'`
# leaves them (a string) inside a nested value.
_BOOLEANS = {"true": True, "false": False}


def _coerced(instance, schema: dict):
    """``instance`` with strings made numbers (booleans) where the schema wants only a
    number (a boolean):
    `--config 'sweep={cycles: 10}'` hands Snakemake's parser a nested value it leaves
    as the string '10'. A string that is no number is left for the schema to refuse,
    and keys that take strings too (mu: "1e-8" keeps its spelling) keep them."""
    kind = schema.get("type")
    if isinstance(instance, str) and kind == "boolean" and instance.lower() in _BOOLEANS:
        return _BOOLEANS[instance.lower()]
    if isinstance(instance, str) and kind in ("integer", "number"):
        try:
            value = int(instance) if kind == "integer" else float(instance)
        except ValueError:
            return instance
        return value
    if isinstance(instance, dict):
        properties = schema.get("properties", {})
        return {k: _coerced(v, properties.get(k, {})) for k, v in instance.items()}
    if isinstance(instance, list) and isinstance(schema.get("items"), dict):
        return [_coerced(v, schema["items"]) for v in instance]
    return instance


def _fill_defaults(instance: dict, schema: dict) -> dict:
    """Copy of ``instance`` with the schema's defaults filled in, recursively."""
    out = dict(instance)
    for key, sub in schema.get("properties", {}).items():
        if key not in out and "default" in sub:
            out[key] = json.loads(json.dumps(sub["default"]))
        if isinstance(out.get(key), dict) and sub.get("type") == "object":
            out[key] = _fill_defaults(out[key], sub)
    return out


def _finite_type(validator, types, instance, schema):
    """The schema's ``type``, where a number is also finite: NaN and infinity are
    floats that pass every bound (NaN compares false with all of them)."""
    yield from _TYPE(validator, types, instance, schema)
    numeric = {"number", "integer"} & set([types] if isinstance(types, str) else types)
    if numeric and isinstance(instance, float) and not math.isfinite(instance):
        yield jsonschema.ValidationError(
            f"{instance} is not a finite number (NaN and infinity are not allowed)")


_TYPE = jsonschema.Draft202012Validator.VALIDATORS["type"]
# An integer key takes a YAML integer: JSON Schema counts 10.0 as one, but the
# workflow counts with it (range, %), where a float ends in a traceback.
_TYPES = jsonschema.Draft202012Validator.TYPE_CHECKER.redefine(
    "integer", lambda checker, instance: isinstance(instance, int)
    and not isinstance(instance, bool))
_VALIDATOR = jsonschema.validators.extend(jsonschema.Draft202012Validator,
                                          {"type": _finite_type}, type_checker=_TYPES)


def _sweeps(raw: dict) -> list[tuple[str, dict]]:
    """(where, sweep) of the config's sweep and of its study's reference."""
    out = [("sweep", raw.get("sweep"))]
    study = raw.get("speed_vs_error")
    if isinstance(study, dict) and isinstance(study.get("reference"), dict):
        out.append(("speed_vs_error.reference.sweep", study["reference"].get("sweep")))
    return [(where, sweep) for where, sweep in out if isinstance(sweep, dict)]


def _check_mu_values(raw: dict) -> None:
    """mu values are numbers >= 0 (a negative one gets its own message rather than
    the schema's generic one). Malformed sweeps are left to the schema."""
    for at, sweep in _sweeps(raw):
        mus = sweep.get("mu") if isinstance(sweep.get("mu"), list) else []
        runs = sweep.get("runs") if isinstance(sweep.get("runs"), dict) else {}
        labels = [(f"{at}.mu[{k}]", v) for k, v in enumerate(mus)]
        labels += [(f"{at}.runs['{k}']", k) for k in runs]
        for where, value in labels:
            try:
                if isinstance(value, bool):
                    raise TypeError  # YAML's true/false/yes/no
                mu = float(value)
            except (TypeError, ValueError):
                raise ConfigError(f"config error at {where}: {value!r} is not a number; "
                                  "friction must be a number >= 0") from None
            if not math.isfinite(mu) or mu < 0:
                raise ConfigError(f"config error at {where}: mu = {value} is not allowed; "
                                  "friction must be a finite number >= 0")


WORKFLOW_DIR = SCHEMA_PATH.parents[2]  # what the study's scene files are relative to


def _check_scene_files(raw: dict) -> None:
    for k, path in enumerate((raw.get("speed_vs_error") or {}).get("scenes", [])):
        if not (WORKFLOW_DIR / path).resolve().is_relative_to(WORKFLOW_DIR.resolve()):
            raise ConfigError(f"config error at speed_vs_error.scenes[{k}]: {path!r} is "
                              f"not inside the workflow's folder {WORKFLOW_DIR}: name the "
                              "scene's config file relative to it")
        if not (WORKFLOW_DIR / path).is_file():
            raise ConfigError(f"config error at speed_vs_error.scenes[{k}]: no config file "
                              f"{path!r} in {WORKFLOW_DIR} (the paths are relative to the "
                              "workflow)")


MAX_SEED = 2**31 - 1   # netCDF-3 holds a run's seed as an int32 attribute
# A name that becomes a folder (a scene, a study): a letter or digit first, so never
# '.' or '..' or hidden, then letters, digits, '_', '.', '-'; short enough for any
# file system with the file names under it.
NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")
MAX_MU_LABEL = 32


def _check_names(raw: dict) -> None:
    """Every name that becomes a path stays one folder inside results/: the scene and
    the study's name match ``NAME`` whole (a trailing newline included), and mu labels
    are at most ``MAX_MU_LABEL`` characters."""
    named = [("scene", raw.get("scene"))]
    study = raw.get("speed_vs_error")
    if isinstance(study, dict) and "name" in study:
        named.append(("speed_vs_error.name", study["name"]))
    for where, name in named:
        if isinstance(name, str) and not NAME.fullmatch(name):
            raise ConfigError(
                f"config error at {where}: {name!r} cannot name a folder under results/: "
                "use 1 to 64 letters, digits, '_', '.' or '-', starting with a letter or "
                "digit")
    for at, sweep in _sweeps(raw):
        runs = sweep.get("runs")
        for key in runs if isinstance(runs, dict) else {}:
            if len(str(key)) > MAX_MU_LABEL:
                raise ConfigError(f"config error at {at}.runs: the mu {str(key)[:20]!r}... "
                                  f"is longer than {MAX_MU_LABEL} characters")


# Runs one config may plan: Snakemake's plan of 1000 runs (12,000 jobs) takes about
# a minute here and grows faster than linearly; the paper's sweep is 71 runs.
MAX_RUNS = 2000


def _check_sweep_size(raw: dict) -> None:
    """Refuse a sweep of more than MAX_RUNS runs before anything expands it."""
    for at, sweep in _sweeps(raw):
        mus, seeds, runs = (sweep.get(k) for k in ("mu", "seeds", "runs"))
        if isinstance(runs, dict):
            count = sum(len(v) if isinstance(v, list) else 1 for v in runs.values())
        else:
            count = (len(mus) if isinstance(mus, list) else 1) * (
                len(seeds) if isinstance(seeds, list) else 1)
        if count > MAX_RUNS:
            raise ConfigError(f"config error at {at}: {count} runs, more than the {MAX_RUNS} "
                              "one config may plan (planning grows faster than the runs); "
                              "split the sweep into several scenes")


def _check_seeds(cfg: dict) -> None:
    """A runs table's seeds (first_seed, first_seed + 1, ...) stay within MAX_SEED."""
    sweep = cfg["sweep"]
    if "runs" in sweep:
        last = sweep["first_seed"] + sum(len(v) for v in sweep["runs"].values()) - 1
        if last > MAX_SEED:
            raise ConfigError(f"config error at sweep.first_seed: its runs take seeds up to "
                              f"{last}, beyond {MAX_SEED}, the largest every file holds "
                              "exactly")


def _first_repeat(values, key=lambda v: v):
    """(earlier, later) of the first two of ``values`` with the same key, or None."""
    seen = {}
    for index, value in enumerate(values):
        earlier = seen.setdefault(key(value), index)
        if earlier != index:
            return values[earlier], value
    return None


def _check_no_repeats(raw: dict) -> None:
    """Each mu and each seed once: a repeated mu would silently become one run, or
    (spelt differently: 0.1 and "0.10") the same run planned twice with one seed."""
    for at, sweep in _sweeps(raw):
        for key, values in (("mu", sweep.get("mu") or []),
                            ("runs", list(sweep.get("runs") or {}))):
            repeat = _first_repeat(values, key=float)
            if repeat:
                a, b = repeat
                same = f"{a!r} is listed twice" if mu_label(a) == mu_label(b) else (
                    f"{a!r} and {b!r} are the same friction coefficient")
                advice = ("list each mu once" if key == "mu" else
                          "list all runs of one mu under one key")
                raise ConfigError(f"config error at {at}.{key}: {same} (mu = {float(a):g}); "
                                  f"{advice}")
        repeat = _first_repeat(sweep.get("seeds") or [])
        if repeat:
            raise ConfigError(f"config error at {at}.seeds: seed {repeat[0]} is listed twice; "
                              "two runs with one seed are the same run: list each seed once")


def validate(raw: dict) -> tuple[dict, list[str]]:
    """Validate ``raw`` against the schema; return (config with defaults, warnings).

    Raises ConfigError naming the first offending key. Checks beyond the schema: mu
    values are numbers >= 0; the timestep resolves the Hertz contact time at the
    configured pressure, stiffness and masses; the cycle is a whole number of steps
    divisible by 4 and by samples_per_cycle; every run outlasts transient + window.
    """
    if not isinstance(raw, dict):
        raise ConfigError("config error: the config must be a mapping of keys to values")
    schema = _schema()
    _check_names(raw)
    _check_sweep_size(raw)
    raw = _coerced(raw, schema)
    _check_mu_values(raw)
    errors = list(_VALIDATOR(schema).iter_errors(raw))
    if errors:
        # A misspelt key explains most other errors of its block: report it first.
        unknown = [e for e in errors if e.validator == "additionalProperties"]
        raise ConfigError(_describe(unknown[0] if unknown
                                    else jsonschema.exceptions.best_match(errors)))
    _check_no_repeats(raw)
    _check_scene_files(raw)
    cfg = _fill_defaults(raw, schema)
    _check_seeds(cfg)
    warnings = _check_timestep(cfg)
    _check_sampling(cfg)
    _check_sizes(cfg)
    _check_scene(cfg["model"], cfg["protocol"]["strain_amplitude"])
    return cfg, warnings


def _check_timestep(cfg: dict) -> list[str]:
    model, protocol = cfg["model"], cfg["protocol"]
    try:
        t_c = hertz_contact_time(protocol["pressure"], model["kn"], model["density"],
                                 model["d_small"])
    except ArithmeticError:
        t_c = math.nan
    if not (math.isfinite(t_c) and t_c > 0):
        raise ConfigError(
            "config error at protocol.pressure / model.kn / model.density / "
            f"model.d_small: no Hertz contact time follows from pressure "
            f"{protocol['pressure']:g}, kn {model['kn']:g}, density {model['density']:g} "
            f"and d_small {model['d_small']:g} (the numbers are too far apart to compute "
            "with); choose values nearer the paper's")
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
    period = cycle_period(protocol["strain_amplitude"], mean_strain_rate(protocol))
    if not period / protocol["timestep"] <= MAX_STEPS:
        raise ConfigError(
            f"config error at protocol.timestep / protocol.strain_rate: a cycle of "
            f"{period:g} s is {period / protocol['timestep']:.3g} timesteps of "
            f"{protocol['timestep']:g} s, more than an engine counts ({MAX_STEPS})")
    try:
        protocol_steps(period, protocol["timestep"], sampling["samples_per_cycle"])
    except ValueError as err:
        raise ConfigError(f"config error at protocol.timestep / protocol.strain_rate / "
                          f"sampling.samples_per_cycle: {err}") from None
    if "traj_bits" in sampling and sampling["traj_format"] != "compressed":
        raise ConfigError(
            f"config error at sampling.traj_bits: {sampling['traj_bits']} bits need "
            f"sampling.traj_format compressed, not {sampling['traj_format']} (netCDF-3 "
            "files cannot be compressed, so rounding would save nothing)")
    traj_period = sampling["traj_period"]
    if traj_period & (traj_period - 1):
        raise ConfigError(f"config error at sampling.traj_period: {traj_period} is not a "
                          "power of 2 (the banded lag grid's strides are)")
    if traj_period > 1 and sampling["traj_format"] != "compressed":
        raise ConfigError(
            f"config error at sampling.traj_period: a period of {traj_period} needs "
            f"sampling.traj_format compressed, not {sampling['traj_format']} (its per-cycle "
            "flags are stored compressed)")
    cap = cfg["extension"]["max_cycles"]
    for run in expand_runs(cfg):
        if cap and cap < run.cycles:
            raise ConfigError(
                f"config error at extension.max_cycles: {cap} is below the {run.cycles} "
                f"cycles of the run mu={run.mu_label} seed={run.seed}, the shortest it may be")
        needed = sampling["transient_cycles"] + sampling["window_cycles"]
        if run.cycles < needed:
            raise ConfigError(
                f"config error at sweep: the run mu={run.mu_label} seed={run.seed} has "
                f"{run.cycles} cycles, fewer than sampling.transient_cycles + "
                f"sampling.window_cycles = {needed}")
        try:
            place_window(sampling["window_at"], sampling["transient_cycles"],
                         sampling["window_cycles"], run.cycles)
        except ValueError as err:
            raise ConfigError(f"config error at sampling.window_at: for the run "
                              f"mu={run.mu_label} seed={run.seed}, {err}") from None


MAX_STEPS = 2**63 - 1  # an engine's timestep counter (LAMMPS' bigint)
MAX_CHUNKS = 100_000  # jobs of one run: beyond, planning alone exhausts the memory


def _check_sizes(cfg: dict) -> None:
    """Every count the engine and the planner make fits: the steps of the preparation
    and of each run in the engine's step counter, a run's chunks in a workable DAG."""
    protocol, execution = cfg["protocol"], cfg["execution"]
    dt = protocol["timestep"]
    for key in ("compaction_time", "settle_time"):
        if not protocol[key] / dt <= MAX_STEPS:
            raise ConfigError(
                f"config error at protocol.{key}: {protocol[key]:g} s is "
                f"{protocol[key] / dt:.3g} timesteps of {dt:g} s, more than an engine "
                f"counts ({MAX_STEPS})")
    per_cycle = round(cycle_period(protocol["strain_amplitude"], mean_strain_rate(protocol))
                      / dt)
    for run in expand_runs(cfg):
        cycles = planned_cycles(cfg, run)
        if cycles * per_cycle > MAX_STEPS:
            raise ConfigError(
                f"config error at sweep: the run mu={run.mu_label} seed={run.seed} of "
                f"{cycles} cycles is {cycles * per_cycle:.3g} timesteps, more "
                f"than an engine counts ({MAX_STEPS})")
        chunks = -(-cycles // execution["chunk_cycles"])
        if chunks > MAX_CHUNKS:
            raise ConfigError(
                f"config error at execution.chunk_cycles: the run mu={run.mu_label} "
                f"seed={run.seed} of {cycles} cycles would be {chunks} chunks of "
                f"{execution['chunk_cycles']} cycles, more than {MAX_CHUNKS} jobs; "
                "raise execution.chunk_cycles")


def _check_scene(model: dict, strain_amplitude: float) -> None:
    """The shear cell can be laid out (the planner builds it to count the atoms):
    disks far larger or smaller than the box, whose width is fixed in cm, cannot."""
    try:
        _scene_atoms(model["n_mobile"], model["d_small"], model["d_big"],
                     model["small_fraction"], strain_amplitude)
    except (ArithmeticError, ValueError, MemoryError, RuntimeWarning) as err:
        raise ConfigError(
            f"config error at model.d_small / model.d_big / model.n_mobile: no shear cell "
            f"of {model['n_mobile']} disks of {model['d_small']:g} and {model['d_big']:g} cm "
            f"can be laid out in its box ({type(err).__name__}: {err}); the box is "
            "120 cm wide at 10^4 disks, so keep the diameters near 1 cm") from None


@functools.lru_cache(maxsize=64)
def _scene_atoms(n_mobile, d_small, d_big, small_fraction, strain_amplitude) -> int:
    with warnings_module.catch_warnings():
        warnings_module.simplefilter("error", RuntimeWarning)  # overflow in numpy
        scene = build_scene(n_mobile, 1, d_small, d_big, small_fraction, strain_amplitude)
    if not scene.n_atoms > 0:
        raise ValueError("no disks")
    return scene.n_atoms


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


def planned_cycles(cfg: dict, run: Run) -> int:
    """The cycles a run is planned for: its own, or with extension.max_cycles set the
    cap it may grow to (it stops where extension.until holds: stop_rule)."""
    return max(run.cycles, cfg["extension"]["max_cycles"])


def stop_rule(cfg: dict, run: Run) -> dict | None:
    """When a self-extending run stops: {"min_cycles": its cycles, "until": [...]};
    None for a run of fixed length."""
    extension = cfg["extension"]
    if not extension["max_cycles"]:
        return None
    return {"min_cycles": run.cycles, "until": list(extension["until"])}


def run_spec(cfg: dict, run: Run) -> RunSpec:
    """The run's RunSpec; its cycles are the planned ones (planned_cycles)."""
    model, protocol, sampling, execution = (cfg[k] for k in
                                            ("model", "protocol", "sampling", "execution"))
    return RunSpec(
        mu=run.mu, seed=run.seed, cycles=planned_cycles(cfg, run),
        n_mobile=model["n_mobile"], d_small=model["d_small"], d_big=model["d_big"],
        small_fraction=model["small_fraction"], density=model["density"],
        kn=model["kn"], gamma_n=model["gamma_n"],
        pressure=protocol["pressure"], strain_amplitude=protocol["strain_amplitude"],
        strain_rate=mean_strain_rate(protocol), timestep=protocol["timestep"],
        compaction_time=protocol["compaction_time"], settle_time=protocol["settle_time"],
        compaction_mu=protocol["compaction_mu"], spin=preparation_spin(protocol),
        wall_drive=protocol["wall_drive"],
        transient_cycles=sampling["transient_cycles"],
        window_cycles=sampling["window_cycles"],
        window_start=place_window(sampling["window_at"], sampling["transient_cycles"],
                                  sampling["window_cycles"], run.cycles),
        samples_per_cycle=sampling["samples_per_cycle"],
        chunk_cycles=execution["chunk_cycles"], ranks=execution["ranks"],
    )


def mean_strain_rate(protocol: dict) -> float:
    """The drive's mean |d gamma / dt| (s^-1), what RunSpec.strain_rate holds:
    ``protocol.strain_rate`` itself, or with ``protocol.rate_is: peak`` that rate read
    as the sinusoid's peak, 2 / pi of it (docs/model-choices.md)."""
    rate = protocol["strain_rate"]
    return rate * 2.0 / math.pi if protocol["rate_is"] == "peak" else rate


def preparation_spin(protocol: dict) -> float:
    """The rms angular velocity (rad/s) the disks are created with: ``protocol.spin``,
    or when that is unset half the mean strain rate, the mean shear flow's rotation
    rate."""
    spin = protocol.get("spin")
    return 0.5 * mean_strain_rate(protocol) if spin is None else float(spin)


def config_sha256(cfg: dict) -> str:
    """Hash of the validated config (defaults filled), independent of key order."""
    return hashlib.sha256(json.dumps(cfg, sort_keys=True).encode()).hexdigest()


class _StrictLoader(yaml.SafeLoader):
    """YAML as a config needs it: a key given twice and an alias (``*name``, which can
    expand a small file into gigabytes) are errors with their line, not the last
    value silently or a hang."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.events.AliasEvent):
            mark = self.peek_event().start_mark
            raise yaml.constructor.ConstructorError(
                None, None, "aliases (*name) are not allowed in a config: write the "
                "value out", mark)
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"the key {key!r} is given twice", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)


def read_yaml(path):
    """The YAML config file ``path`` read strictly (``_StrictLoader``); ConfigError
    naming the file and line of what is wrong."""
    path = Path(path)
    try:
        return yaml.load(path.read_text(), Loader=_StrictLoader)
    except OSError as err:
        raise ConfigError(f"{path}: cannot be read: {err.strerror}") from None
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark
        raise ConfigError(f"{path}, line {mark.line + 1}, column {mark.column + 1}: "
                          f"{err.problem}") from None
    except yaml.YAMLError as err:
        raise ConfigError(f"{path}: not valid YAML: {err}") from None


def load(path) -> tuple[dict, list[str]]:
    """Read and validate a YAML config file; errors name the file too."""
    raw = read_yaml(path)
    try:
        return validate(raw)
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from None

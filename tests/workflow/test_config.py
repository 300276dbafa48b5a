"""Config validation at the door, and the sweeps the configs plan."""

import copy
import math
import subprocess
import sys
from collections import Counter
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from shear_workflow import config_doc, configuration
from shear_workflow import job_resources
from shear_workflow import layout
from shear_workflow import study
from conftest import TINY, snakemake
from shear_workflow.configuration import ConfigError

ROOT = Path(__file__).resolve().parents[2]


def tiny():
    return yaml.safe_load((ROOT / "configs" / "tiny.yaml").read_text())


def with_value(path, value):
    cfg = tiny()
    node = cfg
    for key in path[:-1]:
        node = node.setdefault(key, {})
    node[path[-1]] = value
    return cfg


@pytest.mark.parametrize("path, value, expected", [
    (("sweep", "mu"), [0, -0.1], r"sweep\.mu\[1\]: mu = -0\.1 .*>= 0"),
    (("sweep", "mu"), ["abc"], r"sweep\.mu\[0\]: 'abc' is not a number"),
    (("model", "n_mobile"), 0, r"model\.n_mobile: 0 is less than the minimum of 20"),
    (("model", "n_mobile"), -5, r"model\.n_mobile"),
    (("sweep", "cycles"), 0, r"sweep\.cycles: 0 is less than the minimum of 1"),
    (("sweep", "cycles"), 2.5, r"sweep\.cycles: 2\.5 is not of type 'integer'"),
    (("protocol", "strain_amplitude"), 0.5, r"protocol\.strain_amplitude: 0\.5 is greater than or equal to the maximum of 0\.5"),
    (("protocol", "strain_amplitude"), 0.0, r"protocol\.strain_amplitude: 0\.0 is less than or equal to the minimum of 0"),
    (("model", "n_mobil"), 100, r"model: unknown key 'n_mobil' \(did you mean 'n_mobile'\?\)"),
    (("sampling", "window_cycle"), 3, r"sampling: unknown key 'window_cycle' \(did you mean 'window_cycles'\?\)"),
])
def test_bad_values_are_rejected_naming_the_key(path, value, expected):
    with pytest.raises(ConfigError, match=expected):
        configuration.validate(with_value(path, value))


def test_misspelt_top_level_key():
    cfg = tiny()
    cfg["protcol"] = cfg.pop("protocol")
    with pytest.raises(ConfigError, match=r"unknown key 'protcol' \(did you mean 'protocol'\?\)"):
        configuration.validate(cfg)


def test_too_large_timestep_is_refused_with_both_numbers():
    # By hand: delta = (P d_s / (kn sqrt(R*)))^(2/3) = (9.81e-4)^(2/3) = 9.873e-3 cm,
    # k = 3/2 kn sqrt(R* delta) = 1.4905e7, m_eff = pi/8 g, t_c = pi sqrt(m_eff / k)
    # = 5.10e-4 s at the paper's pressure and stiffness: the limit t_c/4 = 1.27e-4 s.
    cfg = with_value(("protocol", "timestep"), 2.0e-4)
    cfg["protocol"]["strain_rate"] = 0.1  # keeps the period a whole number of steps
    with pytest.raises(ConfigError, match=r"protocol\.timestep: 0\.0002 s exceeds the stability "
                                          r"limit t_c/4 = 0\.000127 s \(Hertz contact time "
                                          r"t_c = 0\.00051 s"):
        configuration.validate(cfg)


def test_timestep_guard_can_be_overridden_for_stability_studies():
    cfg = with_value(("protocol", "timestep"), 2.0e-4)
    cfg["protocol"]["allow_unstable_timestep"] = True
    _, warnings = configuration.validate(cfg)
    assert "above t_c/6" in warnings[0]


def test_timestep_above_a_sixth_of_contact_time_warns_with_both_numbers():
    cfg = with_value(("protocol", "timestep"), 1.0e-4)
    _, warnings = configuration.validate(cfg)
    assert len(warnings) == 1
    assert "t_c/6 = 8.5e-05 s" in warnings[0] and "t_c = 0.00051 s" in warnings[0]
    assert configuration.validate(with_value(("protocol", "timestep"), 8.0e-5))[1] == []


def test_period_must_be_whole_steps_divisible_by_samples():
    cfg = with_value(("sampling", "samples_per_cycle"), 24)  # 4000 steps / 24
    with pytest.raises(ConfigError, match=r"not divisible by samples_per_cycle = 24"):
        configuration.validate(cfg)


def test_run_shorter_than_transient_plus_window_is_refused():
    with pytest.raises(ConfigError, match=r"fewer than sampling\.transient_cycles"):
        configuration.validate(with_value(("sweep", "cycles"), 4))


@pytest.mark.parametrize("at, window", [("end", (7, 10)), ("start", (2, 5)), (4, (4, 7))])
def test_the_window_lies_where_window_at_says(at, window):
    """Tiny: transient 2, window 3, 10 cycles. The default, end, is the last three."""
    cfg, _ = configuration.validate(with_value(("sampling", "window_at"), at))
    assert configuration.run_spec(cfg, configuration.expand_runs(cfg)[0]).window == window


def test_a_self_extending_runs_window_stays_at_the_end_of_its_shortest_length():
    cfg = with_value(("extension", "max_cycles"), 30)
    cfg, _ = configuration.validate(cfg)
    spec = configuration.run_spec(cfg, configuration.expand_runs(cfg)[0])
    assert (spec.cycles, spec.window) == (30, (7, 10))


@pytest.mark.parametrize("at, expected", [
    (1, r"window of 3 cycles from cycle 1 does not lie in the kept cycles 2\.\.10"),
    (8, r"window of 3 cycles from cycle 8 does not lie in the kept cycles 2\.\.10"),
    ("middle", r"sampling\.window_at"),
])
def test_a_window_outside_the_kept_cycles_is_refused_naming_the_key(at, expected):
    with pytest.raises(ConfigError, match=expected):
        configuration.validate(with_value(("sampling", "window_at"), at))


def test_a_self_extending_run_is_planned_to_its_cap_and_stops_by_its_rule():
    cfg, _ = configuration.validate(with_value(("extension", "max_cycles"), 30))
    run = configuration.expand_runs(cfg)[0]
    assert configuration.run_spec(cfg, run).cycles == 30
    assert configuration.stop_rule(cfg, run) == {
        "min_cycles": 10, "until": ["steady", "tau_tmsd", "tau_cont"]}
    fixed, _ = configuration.validate(tiny())
    assert configuration.stop_rule(fixed, configuration.expand_runs(fixed)[0]) is None
    with pytest.raises(ConfigError, match=r"extension\.max_cycles: 8 is below the 10 cycles "
                       r"of the run mu=0 seed=1"):
        configuration.validate(with_value(("extension", "max_cycles"), 8))


def test_grid_and_table_cannot_be_mixed():
    cfg = tiny()
    cfg["sweep"]["runs"] = {"0.1": [10]}
    with pytest.raises(ConfigError, match=r"sweep: give either `mu` and `cycles`"):
        configuration.validate(cfg)


def test_valid_edit_passes_and_fills_defaults():
    cfg = tiny()
    cfg["sweep"]["mu"].append(0.3)
    cfg["sweep"]["seeds"] = [1, 2]
    validated, warnings = configuration.validate(cfg)
    assert warnings == []
    assert validated["model"]["kn"] == 2.0e8 and validated["protocol"]["pressure"] == 98100
    runs = configuration.expand_runs(validated)
    assert [(r.mu_label, r.seed) for r in runs][-2:] == [("0.3", 1), ("0.3", 2)]
    assert len(runs) == 8


def test_adding_a_mu_keeps_every_existing_run_unchanged():
    base, _ = configuration.validate(tiny())
    more = tiny()
    more["sweep"]["mu"].append(0.05)
    grown, _ = configuration.validate(more)
    old = {(r.mu_label, r.seed): configuration.run_spec(base, r) for r in configuration.expand_runs(base)}
    new = {(r.mu_label, r.seed): configuration.run_spec(grown, r) for r in configuration.expand_runs(grown)}
    assert set(new) - set(old) == {("0.05", 1)}
    assert all(new[key] == spec for key, spec in old.items())


def test_mu_keeps_its_spelling():
    cfg = with_value(("sweep", "mu"), ["1e-8", 0.01, 1.0, 0])
    validated, _ = configuration.validate(cfg)
    assert [r.mu_label for r in configuration.expand_runs(validated)] == ["1e-8", "0.01", "1.0", "0"]


# Extended Data Table I of the paper, typed by hand: mu -> cycles (10^4) of each run.
PAPER_TABLE = {
    "0": [6], "1e-8": [6], "1e-7": [6], "1e-6": [6], "1e-5": [6], "0.0001": [6],
    "0.001": [6, 6], "0.002": [18, 30], "0.003": [6, 12], "0.005": [16, 24], "0.008": [6],
    "0.01": [14, 48], "0.012": [30], "0.013": [36, 84], "0.014": [24, 60], "0.015": [66, 72],
    "0.016": [24, 30], "0.018": [18], "0.02": [2, 12, 18, 54], "0.03": [2], "0.05": [2],
    "0.07": [2, 6], "0.1": [6, 6], "0.12": [6], "0.14": [6], "0.16": [24, 24],
    "0.18": [18, 24], "0.2": [23, 24, 24], "0.21": [24, 60], "0.22": [24, 72],
    "0.23": [48, 90], "0.24": [30, 60, 66], "0.25": [54], "0.26": [48, 72], "0.28": [12, 48],
    "0.3": [12, 72, 84], "0.32": [6], "0.35": [6], "0.4": [6], "0.5": [6], "0.7": [6],
    "1": [6], "3": [6], "10": [6],
}


def test_paper_config_plans_one_run_per_table_entry():
    cfg, warnings = configuration.load(ROOT / "configs" / "paper.yaml")
    assert warnings == []
    runs = configuration.expand_runs(cfg)
    assert len(runs) == 71
    planned = {}
    for run in runs:
        planned.setdefault(run.mu_label, []).append(run.cycles)
    assert planned == {mu: [c * 10_000 for c in cycles] for mu, cycles in PAPER_TABLE.items()}
    assert len({run.seed for run in runs}) == 71, "every run its own initial packing"
    assert Counter(len(v) for v in PAPER_TABLE.values()) == Counter({1: 22, 2: 18, 3: 3, 4: 1})
    spec = configuration.run_spec(cfg, runs[0])
    assert (spec.n_mobile, spec.kn, spec.gamma_n, spec.pressure, spec.timestep,
            spec.strain_amplitude, spec.strain_rate) == (10000, 2e8, 11900, 98100, 4e-5, 0.05, 0.1)
    assert spec.steps.per_cycle == 50_000
    assert spec.inertial_number == pytest.approx(3.6e-4, rel=0.02)


def test_every_shipped_config_is_valid():
    for path in [ROOT / "config.yaml", *sorted((ROOT / "configs").glob("*.yaml"))]:
        configuration.load(path)


def test_load_names_the_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    cfg = copy.deepcopy(tiny())
    cfg["model"]["n_mobile"] = 0
    bad.write_text(yaml.safe_dump(cfg))
    with pytest.raises(ConfigError, match=r"bad\.yaml: config error at model\.n_mobile"):
        configuration.load(bad)


def test_samples_per_cycle_must_include_maximal_strain():
    with pytest.raises(ConfigError, match=r"sampling\.samples_per_cycle: 30 is not a multiple of 4"):
        configuration.validate(with_value(("sampling", "samples_per_cycle"), 30))


def test_the_config_page_is_the_schema_rendered_and_says_every_key():
    schema = configuration.load_schema()
    page = (ROOT / "docs" / "config.md").read_text()
    assert page == config_doc.render(schema), (
        "docs/config.md is stale: python -m shear_workflow.config_doc > docs/config.md")
    for key, entry, _ in config_doc.config_keys(schema):
        assert entry.get("description"), f"the schema gives {key} no description"
    for section, sub in schema["properties"].items():  # the walk missed no key
        for key in sub.get("properties", {}) or [None]:
            assert f"`{section}.{key}`" in page if key else f"`{section}`" in page


@pytest.mark.parametrize("value, shown", [(2.0e8, "2e8"), (4.0e-5, "4e-5"), (1.0, "1.0"),
                                          (0.3, "0.3"), (98100, "98100"), (0.0, "0.0")])
def test_the_config_page_spells_numbers_as_a_config_would(value, shown):
    assert config_doc.format_number(value) == shown


def test_a_pack_still_moving_after_preparation_is_refused():
    cfg, _ = configuration.validate(tiny())
    spec = configuration.run_spec(cfg, configuration.expand_runs(cfg)[0])
    # 0.5 m_s (0.02 sqrt(P / rho))^2 = 0.5 (pi / 4) (6.264 cm/s)^2 = 15.4 erg
    assert spec.settled_ke_limit == pytest.approx(15.41, rel=1e-3)
    spec.check_settled(0.15)  # the default scene's packs: 0.007-0.15 erg per disk
    with pytest.raises(ValueError, match=r"still moving .* raise protocol\.compaction_time \(now 0\.4 s\)"):
        spec.check_settled(2700.0)  # N = 10^4 after 0.6 s of compaction


# --- Every key of the schema, bad values generated from the schema itself ---------

NAN, INF = float("nan"), float("inf")


def schema_keys(schema=None, path=()):
    """(path, subschema) of every key of the schema; an array's items are the key
    with [0], a table's values (sweep.runs) the key with ['0.1']."""
    schema = configuration.load_schema() if schema is None else schema
    for key, sub in schema.get("properties", {}).items():
        yield path + (key,), sub
        yield from schema_keys(sub, path + (key,))
        if "items" in sub:
            yield path + (key, 0), sub["items"]
        if isinstance(sub.get("additionalProperties"), dict):
            yield path + (key, "0.1"), sub["additionalProperties"]
            yield path + (key, "0.1", 0), sub["additionalProperties"]["items"]


def resolve(sub):
    ref = sub.get("$ref")
    return configuration.load_schema()["$defs"][ref.rsplit("/", 1)[1]] if ref else sub


def bad_values(sub):
    """Values the key's own schema forbids: another type, NaN and infinity for a
    number, a number beyond each bound, another spelling, an unknown subkey."""
    sub = resolve(sub)
    if "anyOf" in sub:  # mu: a number >= 0 or its spelling
        return ["abc", -0.1, NAN, INF, -INF, True, None]
    kind = sub.get("type")
    out = {"object": [5, "x"], "array": [5, "x", {}], "string": [5, None],
           "boolean": ["yes", 1], "number": ["x", None, True, [1.0]],
           "integer": ["x", None, True, 2.0, 1.5]}.get(kind, [])
    if kind in ("number", "integer"):
        out += [NAN, INF, -INF]
        for key, step in (("minimum", -1), ("exclusiveMinimum", 0),
                          ("maximum", 1), ("exclusiveMaximum", 0)):
            if key in sub:
                out.append(sub[key] + step)
        if "multipleOf" in sub:
            out.append(sub["multipleOf"] * 3 + 1)
    if "enum" in sub:
        out.append("no-such-" + str(sub["enum"][0]))
    if "pattern" in sub:
        out.append("a b/c")
    if kind == "object" and sub.get("additionalProperties") is False:
        out.append({"no_such_key": 1})
    return out


def config_with(path, value):
    """The tiny config (its runs as a table for the table's keys) with ``value`` at
    ``path``."""
    cfg = tiny()
    if path[:2] in (("sweep", "runs"), ("sweep", "first_seed")):
        cfg["sweep"] = {"runs": {"0.1": [10]}}
    node = cfg
    for key, nxt in zip(path[:-1], path[1:]):
        if isinstance(node, list):
            node = node[key]
            continue
        if key not in node or not isinstance(node[key], (dict, list)):
            node[key] = [None] if isinstance(nxt, int) else {}
        node = node[key]
    if isinstance(node, list):
        node[path[-1]] = value
    elif path[-1] == "0.1" and path[-2] == "runs":  # a table's value
        node["0.1"] = value
    else:
        node[path[-1]] = value
    return cfg


def where(path):
    return "".join(f"[{p}]" if isinstance(p, int) else (f"['{p}']" if p == "0.1" else f".{p}")
                   for p in path).lstrip(".")


def check(cfg):
    """Everything the workflow does with a config before the first job."""
    valid, _ = configuration.validate(cfg)
    study.scene_configs(valid, ROOT)
    return valid


CASES = [(path, value) for path, sub in schema_keys() for value in bad_values(sub)]


def case_id(case):
    path, value = case
    return f"{where(path)}={value!r}"


def test_every_key_of_the_schema_gets_bad_values():
    keys = {where(path) for path, _ in CASES}
    for path, _ in schema_keys():
        assert where(path) in keys or resolve(_).get("type") is None, where(path)
    numbers = [p for p, sub in schema_keys() if resolve(sub).get("type") in ("number", "integer")]
    assert len(numbers) > 30  # every number key, each tried with NaN and both infinities
    for p in numbers:
        tried = [v for q, v in CASES if q == p and isinstance(v, float)]
        assert any(v != v for v in tried) and INF in tried and -INF in tried, where(p)


@pytest.mark.parametrize("path, value", CASES, ids=map(case_id, CASES))
def test_a_bad_value_of_any_key_is_a_config_error_naming_it(path, value):
    cfg = config_with(path, value)
    with pytest.raises(ConfigError) as err:
        check(cfg)
    message = str(err.value)
    named = where(path)
    # A table's or an array's bad item may be reported at the table or array.
    candidates = {named, where(path[:-1]) if isinstance(path[-1], int) else named}
    if path[-2:-1] == ("runs",) or path[-3:-2] == ("runs",):
        candidates.add("sweep.runs")
    assert any(f"config error at {c}" in message for c in candidates), message
    if isinstance(value, float) and not math.isfinite(value) and "'integer'" not in message:
        assert "not a finite number" in message or "friction must be a finite number" in message


@pytest.mark.parametrize("key", ["pressure", "compaction_time"])
@pytest.mark.parametrize("value", [NAN, INF])
def test_non_finite_protocol_numbers_are_named(key, value):
    with pytest.raises(ConfigError, match=rf"config error at protocol\.{key}: {value} is not a "
                                          r"finite number \(NaN and infinity are not allowed\)"):
        configuration.validate(with_value(("protocol", key), value))


@pytest.mark.parametrize("sweep, expected", [
    ({"mu": [0.1, 0.1], "seeds": [1], "cycles": 10},
     r"config error at sweep\.mu: 0\.1 is listed twice \(mu = 0\.1\); list each mu once"),
    ({"mu": [0.1, "0.10"], "seeds": [1], "cycles": 10},
     r"config error at sweep\.mu: 0\.1 and '0\.10' are the same friction coefficient"),
    ({"mu": ["1e-5", 0.00001], "seeds": [1], "cycles": 10},
     r"config error at sweep\.mu: '1e-5' and 1e-05 are the same friction coefficient"),
    ({"mu": [0.1], "seeds": [1, 2, 1], "cycles": 10},
     r"config error at sweep\.seeds: seed 1 is listed twice"),
    ({"runs": {"0.1": [10], "0.10": [10]}},
     r"config error at sweep\.runs: '0\.1' and '0\.10' are the same friction coefficient "
     r".*list all runs of one mu under one key"),
])
def test_repeated_mu_or_seed_is_refused(sweep, expected):
    cfg = tiny()
    cfg["sweep"] = sweep
    with pytest.raises(ConfigError, match=expected):
        configuration.validate(cfg)


def test_repeated_reference_seed_is_refused():
    cfg = tiny()
    cfg["speed_vs_error"]["reference"]["sweep"]["seeds"] = [2, 2]
    with pytest.raises(ConfigError, match=r"config error at speed_vs_error\.reference\.sweep\.seeds: "
                                          r"seed 2 is listed twice"):
        configuration.validate(cfg)


FUZZ = [NAN, INF, 1e308, 5e-324, -1, 0, 10**40, None, "x", True, [], {}]


def test_no_value_of_any_key_ends_in_a_traceback():
    """Valid or a ConfigError, for the values that broke the planner's arithmetic."""
    for path, _ in schema_keys():
        for value in FUZZ:
            try:
                cfg = check(config_with(path, value))
            except ConfigError:
                continue
            for scene in study.scene_configs(cfg, ROOT).values():
                for run in configuration.expand_runs(scene):
                    spec = configuration.run_spec(scene, run)
                    job_resources.prepare_minutes(spec)
                    job_resources.job_minutes(spec, 0, 0, 1, 1440)
                    job_resources.run_jobs(spec, 1440)
                    job_resources.spec_mem_mb(spec)


@pytest.mark.parametrize("edit, expected", [
    (("protocol", "compaction_time", INF),
     "config error at protocol.compaction_time: inf is not a finite number"),
    (("sweep", "mu", [0.1, "0.10"]),
     "config error at sweep.mu: 0.1 and '0.10' are the same friction coefficient"),
])
@pytest.mark.workflow
def test_the_workflow_names_the_key_instead_of_a_traceback(tmp_path, edit, expected):
    section, key, value = edit
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(with_value((section, key), value)))
    proc = snakemake(tmp_path, "-n", config=bad, check=False)
    assert proc.returncode != 0
    said = proc.stderr + proc.stdout
    assert f"error: {expected}" in said
    # the message alone: no traceback, no Snakefile frames, no raw schema
    assert "Traceback" not in said and 'File "' not in said and "{'type'" not in said, said
    assert not (tmp_path / "results").exists()


# ---------------------------------------------------------------- --config overrides

def test_strings_become_numbers_where_the_schema_wants_one():
    # Snakemake hands a nested --config value over as text: 'sweep={cycles: 10}'.
    raw = yaml.safe_load(TINY.read_text())
    raw["sweep"] = {"mu": ["1e-8", 0.1], "seeds": ["1"], "cycles": "10"}
    raw["protocol"]["pressure"] = "98100.0"
    cfg, _ = configuration.validate(raw)
    assert cfg["sweep"]["cycles"] == 10 and cfg["sweep"]["seeds"] == [1]
    assert cfg["protocol"]["pressure"] == 98100.0
    assert cfg["sweep"]["mu"] == ["1e-8", 0.1]  # a mu keeps its spelling
    raw["sweep"]["cycles"] = "ten"
    with pytest.raises(ConfigError, match=r"sweep.cycles: 'ten' is not of type 'integer'"):
        configuration.validate(raw)



def test_true_and_false_become_booleans_where_the_schema_wants_one():
    # --config 'sampling={keep_dumps: true}' hands the nested value over as 'true'.
    raw = yaml.safe_load(TINY.read_text())
    raw["sampling"]["keep_dumps"] = "true"
    raw["sampling"]["keep_contact_samples"] = "False"
    cfg, _ = configuration.validate(raw)
    assert cfg["sampling"]["keep_dumps"] is True
    assert cfg["sampling"]["keep_contact_samples"] is False
    raw["sampling"]["keep_dumps"] = "yes"  # not YAML 1.2's: refused, the key named
    with pytest.raises(ConfigError, match=r"sampling.keep_dumps: 'yes' is not of type"):
        configuration.validate(raw)

@pytest.mark.workflow
@pytest.mark.engine
def test_config_overrides_apply_to_the_default_scene(tmp_path):
    """--config without --configfile overrides config.yaml's keys (it used to replace
    the whole config and fail on the missing scene)."""
    cmd = [sys.executable, "-m", "snakemake", "-n", "--cores", "2", "-s",
           str(ROOT / "Snakefile"), "--directory", str(tmp_path), "--config",
           "sweep={mu: [0, 0.5], seeds: [1], cycles: 60}", "execution={ranks: 2}"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    plan = proc.stdout + proc.stderr
    assert layout.engine_file("prepared.restart", "default", "0.5", 1) in plan
    assert "mu0.001" not in plan  # the sweep is the override's, the rest config.yaml's
    assert "tasks=2" in plan  # execution.ranks = 2: two tasks a chunk


def test_rounded_coordinates_need_the_compressed_traj_format():
    raw = yaml.safe_load(TINY.read_text())
    raw["sampling"]["traj_bits"] = 23
    with pytest.raises(ConfigError, match=r"config error at sampling.traj_bits: 23 bits need "
                                          r"sampling.traj_format compressed, not amber"):
        configuration.validate(raw)
    raw["sampling"]["traj_format"] = "compressed"
    assert configuration.validate(raw)[0]["sampling"]["traj_bits"] == 23


def test_a_traj_period_is_a_power_of_2_on_the_compressed_traj_format():
    raw = yaml.safe_load(TINY.read_text())
    raw["sampling"]["traj_period"] = 48
    with pytest.raises(ConfigError, match=r"config error at sampling.traj_period: 48 is not a "
                                          r"power of 2"):
        configuration.validate(raw)
    raw["sampling"]["traj_period"] = 64
    with pytest.raises(ConfigError, match=r"config error at sampling.traj_period: a period of "
                                          r"64 needs sampling.traj_format compressed, not amber"):
        configuration.validate(raw)
    raw["sampling"]["traj_format"] = "compressed"
    assert configuration.validate(raw)[0]["sampling"]["traj_period"] == 64
    assert configuration.validate(yaml.safe_load(TINY.read_text()))[0]["sampling"][
        "traj_period"] == 1


def test_the_frames_a_store_on_a_period_grid_keeps():
    """Kept cycles 41 .. 400 (k = 0 .. 359) at P = 64: the multiples of 64 (k = 0, 64,
    .., 320), and off them the window's (k <= 40: constraints, D2min and snapshots
    read them) and the last (where an extension goes on from); the reader sums its
    pairs at the self-overlap distance given."""
    from analysis.dynamics.grid_store import sparse_traj
    spec = SimpleNamespace(transient_cycles=41, window=(41, 81), chunk_cycles=100)
    sparse = sparse_traj(spec, 400, 64, overlap_a=0.03)
    assert sparse.period == 64 and sparse.keep.size == 360
    kept = np.arange(41, 401)[sparse.keep]
    assert kept.tolist() == [*range(41, 82), 105, 169, 233, 297, 361, 400]
    assert sparse.series.keywords == dict(period=64, overlap_a=0.03, workers=0)
    with pytest.raises(ValueError, match="give overlap_a"):
        sparse_traj(spec, 400, 64)
    assert sparse_traj(spec, 400, 1) is None


# -- names that become paths, seeds, the YAML itself (issue "Nothing wrong gets through,
# second round")

@pytest.mark.parametrize("name", ["..", ".", ".hidden", "tiny\n", "a" * 65, "a/b", ""])
def test_a_scene_name_that_is_no_single_folder_is_refused(name):
    with pytest.raises(ConfigError, match=r"config error at scene"):
        configuration.validate(with_value(("scene",), name))


def test_a_sweep_too_large_to_plan_is_refused_before_it_is_expanded(monkeypatch):
    mus = [i * 1e-5 for i in range(100_000)]
    seen = configuration._coerced

    def walked(*args):  # the schema's walk over the list takes seconds at this size
        raise AssertionError("the sweep was walked before its size was checked")

    monkeypatch.setattr(configuration, "_coerced", walked)
    with pytest.raises(ConfigError, match=r"config error at sweep: 100000 runs, more than the "
                       r"2000"):
        configuration.validate(with_value(("sweep", "mu"), mus))
    monkeypatch.setattr(configuration, "_coerced", seen)
    configuration.validate(with_value(("sweep", "mu"), mus[:2000]))  # one seed: at the cap


def test_a_study_name_that_leaves_results_is_refused_and_good_names_pass():
    cfg = with_value(("speed_vs_error",), {"name": "..", "reference": {}, "knobs": {}})
    with pytest.raises(ConfigError, match=r"config error at speed_vs_error\.name: '\.\.'"):
        configuration.validate(cfg)
    configuration.validate(with_value(("scene",), "my.scene-2_b"))


@pytest.mark.parametrize("path", ["/etc/passwd", "../../etc/passwd"])
def test_a_scene_file_outside_the_workflow_is_refused_before_it_is_read(path):
    study = {"reference": {"sweep": {"mu": [0.1], "seeds": [1, 2]}}, "knobs": {},
             "scenes": [path]}
    cfg = with_value(("speed_vs_error",), study)
    with pytest.raises(ConfigError, match=r"speed_vs_error\.scenes\[0\]: .* is not inside"):
        configuration.validate(cfg)


def test_seeds_are_those_every_file_holds_exactly():
    """2^31 - 1 is the largest seed netCDF-3's int32 attribute holds; 2^31 would be
    stored as -2^31, and 2^32 + 1 as 1 (another run's seed)."""
    cfg, _ = configuration.validate(with_value(("sweep", "seeds"), [2**31 - 1]))
    assert configuration.expand_runs(cfg)[0].seed == 2**31 - 1
    for seed in (2**31, 2**32 + 1):
        with pytest.raises(ConfigError, match=r"sweep\.seeds\[0\]"):
            configuration.validate(with_value(("sweep", "seeds"), [seed]))
    table = {"runs": {"0.1": [10, 10]}, "first_seed": 2**31 - 1}
    with pytest.raises(ConfigError, match=r"sweep\.first_seed: its runs take seeds up to "
                                          r"2147483648"):
        configuration.validate(with_value(("sweep",), table))


def test_the_largest_seed_survives_a_netcdf3_attribute(tmp_path):
    import netCDF4
    path = tmp_path / "seed.nc"
    with netCDF4.Dataset(path, "w", format="NETCDF3_64BIT_OFFSET") as ds:
        ds.seed = 2**31 - 1
    with netCDF4.Dataset(path) as ds:
        assert int(ds.seed) == 2**31 - 1


def test_a_pack_too_small_for_its_walls_is_refused_naming_the_key():
    with pytest.raises(ConfigError, match=r"model\.n_mobile"):
        configuration.validate(with_value(("model", "n_mobile"), 19))


@pytest.mark.parametrize("text, expected", [
    ("scene: a\nscene: b\n", r"line 2, column 1: the key 'scene' is given twice"),
    ("a: &x [1, 2]\nb: *x\n", r"line 2, column 4: aliases \(\*name\) are not allowed"),
    ("scene: a\n\tsweep: {}\n", r"line 2, column 1: found character '\\t'"),
])
def test_a_config_file_is_read_strictly_naming_file_and_line(tmp_path, text, expected):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=rf"bad\.yaml, {expected}"):
        configuration.load(path)


@pytest.mark.parametrize("schema, words", [
    ({"type": "integer", "minimum": 20, "maximum": 10_000_000}, "an integer from 20 to 10000000"),
    ({"type": "number", "exclusiveMinimum": 0}, "a number > 0"),
    ({"type": "number", "minimum": 0.5}, "a number >= 0.5"),
    ({"enum": ["end", "start"]}, "one of end, start"),
    ({"type": ["integer", "null"], "minimum": 1}, "an integer or empty (null) >= 1"),
])
def test_what_a_key_allows_is_said_in_words(schema, words):
    assert configuration.allowed_words(schema) == words


def test_a_bad_value_says_what_is_allowed_in_words_not_the_schema():
    with pytest.raises(ConfigError) as err:
        configuration.validate(with_value(("model", "n_mobile"), 5))
    assert str(err.value) == ("config error at model.n_mobile: 5 is less than the minimum of "
                              "20; allowed: an integer from 20 to 10000000")

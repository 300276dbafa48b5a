"""The speed-against-error study of a config (its ``speed_vs_error`` section): a
reference scene and the variants that each move one knob away from it, plus one
variant per listed scene with that scene's combination of knobs.

Every variant is a whole scene (validated like any config) whose runs live under
``results/{name}/{label}/`` and go through the same rules as any other run. Only
the knobs differ: mu, seeds, transient and everything else are the reference's, and
a run is exactly transient + window cycles long (the study reads nothing after).
"""

import copy
from dataclasses import dataclass
from pathlib import Path

from shear_workflow import configuration

# knob -> (config section, key)
KNOBS = {
    "timestep": ("protocol", "timestep"),
    "strain_rate": ("protocol", "strain_rate"),
    "n_mobile": ("model", "n_mobile"),
    "samples_per_cycle": ("sampling", "samples_per_cycle"),
    "window_cycles": ("sampling", "window_cycles"),
}
SECTION = "speed_vs_error"


@dataclass(frozen=True)
class Variant:
    """One point of the study: ``knob`` set to ``value`` (knob 'reference' for the
    reference, 'scene' with the scene's name as value for a scene's combination).
    ``scene`` is the results directory of the runs it reads, which a variant equal to
    an earlier one shares instead of running the same thing twice."""

    knob: str
    value: object
    scene: str


@dataclass(frozen=True)
class Study:
    name: str
    variants: tuple[Variant, ...]
    scenes: dict  # scene directory -> validated config

    @property
    def reference(self) -> Variant:
        return self.variants[0]


def default_name() -> str:
    """A study's name where its section gives none (the schema's default): the
    default study's, whose results a config without a study may read."""
    return configuration.load_schema()["properties"][SECTION]["properties"]["name"]["default"]


def host_config(cfg: dict) -> dict:
    """The config of the host scene's own runs: without the study section, which
    does not change them (nor their provenance hash)."""
    return {k: v for k, v in cfg.items() if k != SECTION}


def _deep_merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _scene_config(base: dict, where: str, scene: str) -> dict:
    """Validate a variant; errors name the study key that made it."""
    cfg = copy.deepcopy(base)
    sampling = cfg["sampling"]
    mus = cfg["sweep"]["mu"]
    cfg["sweep"] = dict(mu=mus, seeds=cfg["sweep"]["seeds"],
                        cycles=sampling["transient_cycles"] + sampling["window_cycles"])
    cfg["scene"] = "study"  # placeholder: the scene pattern allows no '/'
    try:
        valid, _ = configuration.validate(cfg)
    except configuration.ConfigError as err:
        raise configuration.ConfigError(f"{SECTION}.{where}: {err}") from None
    valid["scene"] = scene
    return valid


def knob_values(cfg: dict) -> dict:
    """{knob: value} of a validated config."""
    return {knob: cfg[section][key] for knob, (section, key) in KNOBS.items()}


def _with_knobs(reference: dict, values: dict) -> dict:
    out = copy.deepcopy(reference)
    for knob, value in values.items():
        section, key = KNOBS[knob]
        out[section][key] = value
    return out


def _label(knob: str, value) -> str:
    """The variant's directory name: 'reference', 'timestep-8e-05', 'scene-default'."""
    if knob == "reference":
        return "reference"
    return f"{knob}-{value if knob == 'scene' else repr(value)}"


def plan(cfg: dict, root) -> Study | None:
    """The study of validated config ``cfg`` (None without a ``speed_vs_error``
    section). ``root``: the directory the section's scene files are relative to."""
    section = cfg.get(SECTION)
    if section is None:
        return None
    name = section["name"]
    host = host_config(cfg)
    reference = _scene_config(_deep_merge(host, section["reference"]), "reference",
                              f"{name}/{_label('reference', None)}")
    points = [("reference", "reference", {})]
    points += [(knob, value, {knob: value})
               for knob, values in section["knobs"].items() for value in values]
    for path in section["scenes"]:
        scene_cfg, _ = configuration.load(Path(root, path))
        points.append(("scene", scene_cfg["scene"], knob_values(scene_cfg)))

    variants, scenes, seen = [], {}, {}
    for knob, value, values in points:
        where = "reference" if knob == "reference" else (
            f"scenes ({value})" if knob == "scene" else f"knobs.{knob} = {value!r}")
        variant_cfg = _scene_config(_with_knobs(reference, values), where,
                                    f"{name}/{_label(knob, value)}")
        key = configuration.config_sha256(dict(variant_cfg, scene=""))
        scene = seen.setdefault(key, variant_cfg["scene"])
        scenes.setdefault(scene, variant_cfg)
        variants.append(Variant(knob, value, scene))
    return Study(name=name, variants=tuple(variants), scenes=scenes)


def scene_configs(cfg: dict, root) -> dict:
    """{results directory name: validated config} of every scene ``cfg`` defines:
    its own, then its study's."""
    study = plan(cfg, root)
    own = {cfg["scene"]: host_config(cfg)}
    return own | (study.scenes if study else {})


def table_variants(plan: Study) -> list[dict]:
    """The variants as ``analysis.report.speed_vs_error.error_table`` takes them: knob,
    value, scene and the inertial number of the scene's drive."""
    def inertial_number(cfg):
        return configuration.run_spec(cfg, configuration.expand_runs(cfg)[0]).inertial_number
    return [dict(knob=v.knob, value=v.value, scene=v.scene,
                 inertial_number=inertial_number(plan.scenes[v.scene]))
            for v in plan.variants]

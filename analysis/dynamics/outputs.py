"""What the dynamics stage writes: the variables of dynamics.nc and d2min.nc and the
scalars it adds to summary.json (outputs.md), each declared once."""

from analysis.common.declarations import Quantity, by_name
from analysis.common.statistics import CONFIDENCE
from analysis.dynamics.observables import OBSERVABLES, RELAXATION_RULES

# ---------------------------------------------------------------- dynamics.nc

# The time-correlation functions, each stored also per spatial block (``<name>_block``),
# and what else each makes: declared by its class (analysis.dynamics.observables).
CURVES = tuple(observable.curve for observable in OBSERVABLES)
TMSD, RMSD = (by_name(CURVES)[name] for name in ("tmsd", "rmsd"))

DYNAMICS_NC = (
    *(q for observable in OBSERVABLES for q in observable.declarations()),
    Quantity("n_mobile_block", "1", "mobile particles in the block", ("block",)),
    # The aging test's per-cycle series (analysis.dynamics.aging), at each kept cycle.
    Quantity("z_cycle", "1", "coordination number Z of the mobile particles at the "
             "cycle's start", ("cycle",)),
    Quantity("phi_cycle", "1", "bulk packing fraction at the cycle's start", ("cycle",)),
    Quantity("tmsd_cycle", "centimeter^2", "one-cycle TMSD from the cycle's start",
             ("cycle",)),
    Quantity("contact_survival_cycle", "1", "fraction of the cycle's starting contacts "
             "present at the next cycle's start", ("cycle",)),
    Quantity("moving_cycle", "1", "fraction of the mobile disks that move more than "
             "0.05 d_s in the cycle", ("cycle",)),
    Quantity("wall_height_cycle", "centimeter", "top wall's mean height above the bottom "
             "wall's at the cycle's start", ("cycle",)),
    # The same in blocks of cycles (analysis.dynamics.aging.age_series): the aging figure.
    Quantity("age_cycle", "cycle", "mean kept cycle of the block", ("age",)),
    Quantity("age_tmsd", "centimeter^2", "block mean of the one-cycle TMSD", ("age",)),
    Quantity("age_quiet", "1", "fraction of the block's cycles that are quiet (fewer than "
             "5 % of the mobile disks move more than 0.05 d_s)", ("age",)),
    Quantity("age_broken", "1", "mobile-mobile contacts broken per cycle and mobile disk, "
             "block mean", ("age",)),
    Quantity("age_z", "1", "block mean of Z at the cycles' starts", ("age",)),
    Quantity("age_wall_height", "centimeter", "block mean of the top wall's height",
             ("age",)),
    # The TMSD of the aged pack: origins in the second half of the kept cycles only.
    Quantity("tmsd_aged", "centimeter^2", "TMSD from origins in the second half of the "
             "kept cycles (attribute aged_from: its first cycle)", ("aged_t",)),
    Quantity("tmsd_aged_block", "centimeter^2", "TMSD from origins in the second half of "
             "the kept cycles (attribute aged_from: its first cycle)", ("block", "aged_t")),
    Quantity("aged_t", "cycle", "time lag of the aged TMSD", ("aged_t",)),
    Quantity("cycle", "cycle", "time of the kept cycle's start frame", ("cycle",)),
    Quantity("t", "cycle", "time lag", ("t",)),
    Quantity("block", "1", "spatial block of the cluster bootstrap", ("block",)),
)

# ---------------------------------------------------------------- d2min.nc

D2MIN_NC = (
    Quantity("d2min_cycle", "centimeter^2", "D2min after one cycle", ("atom",)),
    Quantity("d2min_quarter", "centimeter^2", "D2min at maximal strain (quarter cycle)",
             ("atom",)),
)

# ---------------------------------------------------------------- summary.json


def _with_interval(q: Quantity) -> tuple[Quantity, ...]:
    """``q`` and the ends ``<name>_lo``, ``<name>_hi`` of its bootstrap interval."""
    return (q, *(Quantity(f"{q.name}_{end}", q.units, f"{word} end of the {CONFIDENCE:.0%} "
                          f"confidence interval of {q.name}")
                 for end, word in (("lo", "lower"), ("hi", "upper"))))


def _censorable(q: Quantity) -> tuple[Quantity, ...]:
    """``q`` with its interval and the flag ``<name>_censored``."""
    return (*_with_interval(q), Quantity(
        f"{q.name}_censored", "1", f"True when the curve does not reach its level within "
        f"the run: {q.name} is then the longest lag, a lower bound"))


def _slope(curve: Quantity) -> Quantity:
    return Quantity(f"{curve.name}_slope", "1", f"long-time slope of log {curve.name} "
                    f"against log t, over the last decades of lag")


def _at_one_cycle(curve: Quantity) -> Quantity:
    return Quantity(f"{curve.name}_1", curve.units, f"{curve.name} at a lag of one cycle")


# The relaxation times, each the first crossing of a curve's level (interpolated).
RELAXATION_TIMES = tuple(rule.quantity for rule in RELAXATION_RULES)
TAUS = tuple(tau.name for tau in RELAXATION_TIMES)

# outputs.md, "Scalars", in its order.
SCALARS = (
    *_with_interval(_slope(TMSD)), *_with_interval(_slope(RMSD)),
    _at_one_cycle(TMSD), _at_one_cycle(RMSD),
    *(q for tau in RELAXATION_TIMES for q in _censorable(tau)),
)
AGING_SERIES = ("z_cycle", "phi_cycle", "tmsd_cycle", "contact_survival_cycle",
                "moving_cycle", "wall_height_cycle")
# Read off the frames alone: on a period grid (sampling.traj_period) only where the
# stored frames are, so left out of what a run on a grid reports.
FRAME_READ_SERIES = ("moving_cycle", "wall_height_cycle")
_SERIES_UNITS = {"z_cycle": "1", "phi_cycle": "1", "tmsd_cycle": "centimeter^2",
                 "contact_survival_cycle": "1", "moving_cycle": "1",
                 "wall_height_cycle": "centimeter"}
# Beside the contract: the steady-state verdict and the drifts it rests on.
STEADY_STATE = (
    Quantity("steady", "1", "True when every per-cycle series drifts less than its own "
             "noise over the kept cycles (analysis.dynamics.aging); empty when a series "
             "is too short to tell"),
    *(q for name in AGING_SERIES for q in (
        Quantity(f"drift_{name}", _SERIES_UNITS[name], f"change of {name} over the kept "
                 f"cycles, from a line through its block means"),
        Quantity(f"drift_{name}_se", _SERIES_UNITS[name], f"standard error of "
                 f"drift_{name}, from the block means' scatter about the line"))),
)
# Beside the contract: the lags each slope's fit spans, which curves are zero, the
# late TMSD beside the cage size and the pack's compaction, and the quiet cycles.
EXTRA_SCALARS = (
    *(q for curve in (TMSD, RMSD) for q in (
        Quantity(f"{curve.name}_slope_decades", "1",
                 f"decades of lag the fit of {curve.name}_slope spans"),
        Quantity(f"{curve.name}_slope_lag_min", "cycle",
                 f"shortest lag of the fit of {curve.name}_slope"),
        Quantity(f"{curve.name}_slope_lag_max", "cycle",
                 f"longest lag of the fit of {curve.name}_slope"),
        Quantity(f"{curve.name}_zero", "1",
                 f"True for an identically zero {curve.name} curve (its slope is NaN)"))),
    Quantity("tmsd_late", "centimeter^2", "tmsd at the run's longest lag"),
    *_with_interval(Quantity("tmsd_aged_slope", "1", "long-time slope of log tmsd_aged "
                             "against log t, over the last decades of its lags")),
    Quantity("tmsd_aged_late", "centimeter^2", "tmsd_aged at its longest lag"),
    Quantity("aged_from", "cycle", "first origin cycle of tmsd_aged: the second half of "
             "the kept cycles"),
    Quantity("tmsd_late_decompacted", "centimeter^2", "tmsd_late less what the pack's "
             "mean affine compaction under the top wall alone gives at that lag"),
    Quantity("tmsd_cage", "centimeter^2", "the cage size squared (analysis.cage_size): "
             "a caged run's tmsd_late stays below it"),
    Quantity("quiet_fraction", "1", "fraction of the kept cycles that are quiet (fewer "
             "than 5 % of the mobile disks move more than 0.05 d_s)"),
    *STEADY_STATE,
)

"""What the constraints stage writes: the variables of constraints_reduced.nc (the
reduction of the contact samples), the structure that constraints.nc adds to them, and
the scalars the stage adds to summary.json (outputs.md), each declared once.

Long names with ``{force_max}`` and ``{cbar_particle_max}`` are filled by the
reduction with the PDFs' ranges.
"""

from analysis.constraints.percolation import CONTACT_CLASSES
from analysis.common.declarations import Quantity

_CYCLE = "cycle_start"

# ---------------------------------------------------------------- constraints_reduced.nc

ETA_BREAK = Quantity("eta_break", "1",
                     "fraction of the cycle-start contacts absent at the next start", (_CYCLE,))
ETA_SLIDE = Quantity("eta_slide", "1",
                     "fraction present at the next start and sliding at some sample", (_CYCLE,))
ETA_LOCK = Quantity("eta_lock", "1", "fraction present at the next start and never sliding",
                    (_CYCLE,))
ETA_BREAK_ANY = Quantity("eta_break_any", "1", "fraction absent at some sample of the cycle "
                         "or at the next start", (_CYCLE,))
Z_PHASE = Quantity("z_phase", "1", "Z at the phase's sample", (_CYCLE, "phase"))
CBAR_SYSTEM = Quantity("cbar_system", "1",
                       "C-bar, cycle average of C(t) = constraints / contacts", (_CYCLE,))
CBAR_PHASE = Quantity("cbar_phase", "1", "C at the phase's sample", (_CYCLE, "phase"))
RATTLER_FRACTION = Quantity("rattler_fraction", "1", "fraction of mobile particles with < 2 "
                            "contacts at gamma = 0 (wall contacts count)", (_CYCLE,))

REDUCED_NC = (
    Quantity("i", "1", "atom index i of the contact (i < j)", ("contact",)),
    Quantity("j", "1", "atom index j of the contact", ("contact",)),
    Quantity("cycle", "cycle", "start time of the contact's cycle", ("contact",)),
    Quantity("cbar", "1", "C-bar^ij, cycle average of the contact's constraints", ("contact",)),
    Quantity("cbar_particle", "1", "C-bar^i = sum_j C-bar^ij (mobile-mobile contacts)",
             (_CYCLE, "atom")),
    ETA_BREAK, ETA_SLIDE, ETA_LOCK, ETA_BREAK_ANY,
    Quantity("n_start", "1", "contacts at the cycle's start", (_CYCLE,)),
    Quantity("z", "1", "Z-bar of the cycle, 2 contacts / N averaged over samples", (_CYCLE,)),
    CBAR_SYSTEM,
    Quantity("cpp", "1", "C^pp = (1/2N) sum_i C-bar^i", (_CYCLE,)),
    Quantity("cprime", "1", "C' = sum_t constraints / sum_t contacts", (_CYCLE,)),
    Quantity("cpp_mean_field", "1", "mean-field estimate Z-bar C-bar / 2 of C^pp", (_CYCLE,)),
    Z_PHASE, CBAR_PHASE, RATTLER_FRACTION,
    Quantity("n_contacts", "1", "touching mobile-mobile contacts", ("sample",)),
    Quantity("n_constraints", "1", "sum of C^ij over the contacts", ("sample",)),
    Quantity("z_t", "1", "Z(t) = 2 contacts / N", ("sample",)),
    Quantity("c_t", "1", "C(t) = constraints / contacts", ("sample",)),
    Quantity("fn_pdf", "1", "PDF of |Fn| / <|Fn|>_sample", ("phase", "force_bin")),
    Quantity("ft_pdf", "1", "PDF of |Ft| / <|Ft|>_sample", ("phase", "force_bin")),
    Quantity("fn_mean", "dyn", "mean |Fn| over the samples", ("phase",)),
    Quantity("ft_mean", "dyn", "mean |Ft| over the samples", ("phase",)),
    Quantity("fn_outside", "1", "fraction of |Fn| / <|Fn|> beyond {force_max}", ("phase",)),
    Quantity("ft_outside", "1", "fraction of |Ft| / <|Ft|> beyond {force_max}", ("phase",)),
    Quantity("cbar_particle_pdf", "1", "PDF of C-bar^i over particles and cycles",
             ("cbar_bin",)),
    Quantity("cbar_particle_outside", "1", "fraction of C-bar^i beyond {cbar_particle_max}"),
    # coordinates
    Quantity(_CYCLE, "cycle", "start time of the cycle", (_CYCLE,)),
    Quantity("atom", "1", "index of the mobile atom", ("atom",)),
    Quantity("sample", "1", "sample index", ("sample",)),
    Quantity("time", "cycle", "time of the sample", ("sample",)),
    Quantity("strain", "1", "shear strain", ("sample",)),  # when the samples carry it
    Quantity("phase", "cycle", "phase within the cycle", ("phase",)),
    Quantity("force_bin", "1", "bin centre of |F| / <|F|>_sample", ("force_bin",)),
    Quantity("cbar_bin", "1", "bin centre of C-bar^i (bins of width 1/S centred on m/S)",
             ("cbar_bin",)),
)

# ---------------------------------------------------------------- constraints.nc

PHI = Quantity("phi", "1", "bulk packing fraction at gamma = 0", (_CYCLE,))
# The largest-cluster statistics of each contact class, per cycle.
CLUSTER_STATISTICS = {
    "fraction": Quantity("cluster_fraction", "1",
                         "contacts in the class's largest cluster / all contacts",
                         (_CYCLE, "cluster_class")),
    "xextent": Quantity("cluster_xextent", "1",
                        "x-span of the largest cluster / x-span of the mobile centres",
                        (_CYCLE, "cluster_class")),
    "dimension": Quantity("cluster_dimension", "1",
                          "box-counting dimension of the largest cluster",
                          (_CYCLE, "cluster_class")),
    "n_contacts": Quantity("cluster_contacts", "1", "contacts in the class's largest cluster",
                           (_CYCLE, "cluster_class")),
}
STRUCTURE = (
    PHI, *CLUSTER_STATISTICS.values(),
    Quantity("cluster_class", None, "contact class by C-bar^ij: " + ", ".join(
        f"{cls} ({lower:g}, {upper:g}]" for cls, (lower, upper) in CONTACT_CLASSES.items()),
        ("cluster_class",)),
)
CONSTRAINTS_NC = REDUCED_NC + STRUCTURE

# ---------------------------------------------------------------- summary.json


def _window_mean(variable: Quantity, name: str = "", long_name: str = "") -> Quantity:
    """The scalar ``name`` (default: the variable's): ``variable`` (or what
    ``long_name`` says of it) averaged over the window cycles where it is defined."""
    return Quantity(name or variable.name, variable.units,
                    f"{long_name or variable.long_name}, mean over the window cycles "
                    "where defined")


# outputs.md, "Scalars", in its order.
SCALARS = (
    Quantity("zbar", "1", "Z-bar of the window, 2 contacts / N averaged over its samples"),
    _window_mean(Z_PHASE, "z_gamma0", "Z at gamma = 0"),
    _window_mean(Z_PHASE, "z_gammamax", "Z at gamma = gamma0 (phase 1/4)"),
    _window_mean(CBAR_SYSTEM, "cbar"),
    _window_mean(CBAR_PHASE, "cbar_gamma0", "C at gamma = 0"),
    _window_mean(CBAR_PHASE, "cbar_gammamax", "C at gamma = gamma0 (phase 1/4)"),
    Quantity("cpp", "1", "C^pp of the window, constraints summed over its W S samples "
             "/ (N W S)"),
    Quantity("cprime", "1", "C' of the window, sum_t constraints / sum_t contacts"),
    _window_mean(PHI),
    _window_mean(RATTLER_FRACTION),
    *map(_window_mean, (ETA_BREAK, ETA_SLIDE, ETA_LOCK, ETA_BREAK_ANY)),
    *(_window_mean(CLUSTER_STATISTICS[stat], f"cluster_{stat}_{cls}",
                   f"{CLUSTER_STATISTICS[stat].long_name}, class {cls}")
      for cls in CONTACT_CLASSES for stat in ("fraction", "xextent", "dimension")),
)
EXTRA_SCALARS = ()

"""The state of a contact at one sample, from its force magnitudes (docs/physics.md):
broken C = 0 (Fn = 0), sliding C = 1 (|Ft| >= mu (1 - eps) |Fn|), locked C = 2
(|Ft| < mu (1 - eps) |Fn|), with the Coulomb-edge tolerance eps = 1e-6.

Every reading of a state (the constraint reduction, the LIGGGHTS adapter's rebuild,
the benchmarks) goes through this module, so the edge rule is spelt once.
"""

import numpy as np

EPS = 1e-6
BROKEN, SLIDING, LOCKED = 0, 1, 2


def check_mu_eps(mu, eps):
    if not mu >= 0 or not 0 <= eps < 1:
        raise ValueError(f"need mu >= 0 and 0 <= eps < 1, got mu={mu}, eps={eps}")


def touching_locked(fn, ft, mu, eps):
    """Masks (touching, locked) of the records; see ``contact_states``."""
    check_mu_eps(mu, eps)
    fn = np.asarray(fn, dtype=float)
    ft = np.asarray(ft, dtype=float)
    if not (np.all(fn >= 0) and np.all(ft >= 0)):
        raise ValueError("fn and ft must be force magnitudes >= 0 (no NaN)")
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = ft / fn
    return fn > 0, ratio < mu * (1.0 - eps)


def contact_states(fn, ft, mu, eps=EPS):
    """State C of each contact record: 0 broken, 1 sliding, 2 locked (int8).

    broken: |Fn| = 0 (no overlap; the engine lists touching pairs, so a listed
    record is broken only if its normal force is exactly 0);
    locked: |Fn| > 0 and |Ft| / |Fn| < mu (1 - eps);
    sliding: every other touching contact, i.e. |Ft| >= mu (1 - eps) |Fn|, which
    includes contacts exactly at the Coulomb edge |Ft| = mu |Fn| and, at mu = 0,
    every touching contact.

    Robustness: the test compares the ratio r = |Ft| / |Fn| (one correctly rounded
    division, no overflow or underflow of a product even at mu = 1e-8 or extreme
    forces) with t = mu (1 - eps) (two roundings), so the decision is exact for the
    given float64 values except for ratios within ~2 ulp (4e-16 relative) of t, a
    band 1e9 times narrower than the eps band and 1e3 times narrower than the
    1e-12 resolution of the engine's 12 printed digits.
    fn, ft: magnitudes >= 0 in any one force unit. O(n).
    """
    touching, locked = touching_locked(fn, ft, mu, eps)
    return touching.astype(np.int8) + locked

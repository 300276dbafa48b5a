"""Question: Is the broad C-bar^i PDF at mu = 0 (the paper shows peaks at 4 and 5) physics
    of our scene or an artefact of the measurement?
Command:  .venv/bin/python studies/cbar_pdf_mu0.py (after running each scene of
    studies/cbar_pdf/)
Answer:   Physics of the scene, not of the reading: contacts of the near-isostatic
    frictionless pack really open within a cycle, so C-bar^ij is rarely an integer
    (commit 2418ad0, over its five mu = 0 scenes: default, aged, slow, N = 300 and N =
    3000).

The C-bar^i PDF at mu = 0 (issue 13, item 4): physics of the scene or measurement?

Reads the runs of the scenes studies/cbar_pdf/pdf-*.yaml (mu = 0, seed 1; they
keep contacts.nc and the raw sample files; run each first with
`.venv/bin/snakemake --cores 1 --configfile studies/cbar_pdf/pdf-X.yaml`) and
prints, per scene:

- the C-bar^i PDF as measured (constraints.nc): mean, mode, quantiles, the fraction
  of particle-cycles with an integer C-bar^i (every contact present at all S samples
  or absent at all of them), and the weight near 4 and 5;
- contact flicker over each window cycle (samples k = 0..S, the closing sample
  included, mobile-mobile contacts): the share of contacts present at the start that
  are absent at some sample (eta_break_any), the share of all contacts seen in the
  cycle that are not present at all S + 1 samples, the length of the interior gaps
  (absent runs bounded by presence on both sides), and the force just before a gap;
- who flickers: contacts of particles touching a wall, of rattlers;
- the measurement: signed normal forces of the raw dump (fn < 0 is a damped contact
  opening, overlap > 0; the store takes |fn|, so it counts as touching), records with
  |fn| below 1e-6 P d_s, and the C-bar^i PDF re-measured with one-sample gaps (or
  all interior gaps up to 5 samples) filled, with wall contacts counted, and on the
  bulk only;
- with ``--replay``: a 2-cycle continuation of the run from its final restart (a few
  seconds of engine time) dumping the touching pairs with their signed fn and distance
  and all positions at every sample, giving the surface separation of a contact while
  it is absent and its overlap while present, so a one-sample absence can be told
  from chatter at the threshold (separation ~ 0) or a real opening (separation ~
  overlaps ~ 1e-2 d_s); also the overlap of records with fn == 0.

Run: .venv/bin/python studies/cbar_pdf_mu0.py [--replay] [scene ...]
(default: every results/pdf-*/ with a constraints.nc). Prints figures, asserts nothing.
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import re  # noqa: E402
import shutil  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from shear_workflow import layout  # noqa: E402
from analysis.common.dumps import RECORD_COLUMNS, read_blocks  # noqa: E402
from analysis.store.netcdf import open_traj

ROOT = Path(__file__).resolve().parent.parent
P_D = 98100.0 * 1.0  # P d_s, dyn
KN = 2e8
F_TINY = 1e-6 * P_D


RUN = dict(mu="0", seed=1)  # the one run every pdf-* scene has


def run_dir(scene):
    return ROOT / layout.run_dir(scene, **RUN)


def replay_dir(scene):
    """Where the replay works: beside the scene's runs."""
    return ROOT / layout.scene_file("replay", scene)


# ------------------------------------------------------------------ helpers
def pdf_stats(cbar_i, S):
    """Summary of C-bar^i values (array over particle-cycles)."""
    m = np.rint(cbar_i * S).astype(np.int64)
    hist = np.bincount(m, minlength=20 * S)
    # mode on 0.1-wide bins centred on multiples of 0.1
    coarse = np.bincount(np.rint(cbar_i * 10).astype(int), minlength=200)
    integer = (m % S == 0)
    near = {k: float(np.mean(np.abs(cbar_i - k) <= 0.05)) for k in (3, 4, 5, 6)}
    exact = {k: float(np.mean(m == k * S)) for k in (3, 4, 5, 6)}
    return dict(mean=float(cbar_i.mean()), mode=float(np.argmax(coarse) / 10),
                q10=float(np.quantile(cbar_i, 0.1)), q50=float(np.median(cbar_i)),
                q90=float(np.quantile(cbar_i, 0.9)), integer=float(integer.mean()),
                near=near, exact=exact, hist=hist)


def fill_gaps(present, max_len):
    """Presence with interior absent runs of length <= max_len set present."""
    out = present.copy()
    L = present.shape[1]
    for length in range(1, max_len + 1):
        for a in range(1, L - length):
            # run [a, a+length) absent, bounded by presence at a-1 and a+length
            run = ~present[:, a:a + length].any(axis=1)
            ok = run & present[:, a - 1] & present[:, a + length]
            out[ok, a:a + length] = True
    return out


def gap_runs(present):
    """(pair row, start, length) of every interior absent run of ``present``."""
    rows, starts, lengths = [], [], []
    p = present.astype(np.int8)
    d = np.diff(p, axis=1)
    for r in np.flatnonzero((d != 0).any(axis=1)):
        off = np.flatnonzero(d[r] == -1) + 1  # first absent sample of a run
        on = np.flatnonzero(d[r] == 1) + 1  # first present sample after a run
        for a in off:
            b = on[on > a]
            if b.size:
                rows.append(r)
                starts.append(a)
                lengths.append(b[0] - a)
    return np.array(rows, int), np.array(starts, int), np.array(lengths, int)


def cycle_tables(con, wall, S, W, n_atoms):
    """Per window cycle: pair keys (mobile-mobile and wall), presence (pairs, S+1)
    and |fn| (pairs, S+1)."""
    sample = con["sample"].values
    i, j, fn = con["i"].values, con["j"].values, con["fn"].values
    bounds = np.searchsorted(sample, np.arange(0, W * S + 2))
    for c in range(W):
        a, b = bounds[c * S], bounds[c * S + S + 1]
        ii, jj, ff, ss = i[a:b], j[a:b], fn[a:b], sample[a:b] - c * S
        keys = ii.astype(np.int64) * n_atoms + jj
        uk, inv = np.unique(keys, return_inverse=True)
        present = np.zeros((uk.size, S + 1), bool)
        force = np.zeros((uk.size, S + 1))
        present[inv, ss] = True
        force[inv, ss] = ff
        yield c, uk // n_atoms, uk % n_atoms, present, force


def cbar_particle(pi, pj, present, S, n_atoms, mobile_idx, pair_mask):
    cb = present[pair_mask, :S].sum(axis=1) / S
    tot = np.bincount(pi[pair_mask], cb, minlength=n_atoms) + np.bincount(
        pj[pair_mask], cb, minlength=n_atoms)
    return tot[mobile_idx]


def signed_fn_census(dump_paths, n_atoms, wall):
    """Records of the raw sample dumps: total, fn < 0, |fn| < F_TINY, fn == 0
    (mobile-mobile only)."""
    tot = neg = tiny = zero = 0
    neg_abs = []
    for path in dump_paths:
        blocks = list(read_blocks(path, RECORD_COLUMNS, "local"))
        r = np.column_stack([np.concatenate([b.columns[k] for b in blocks])
                             for k in ("id1", "id2", "fn")]) - [1, 1, 0]
        a, b, x = r[:, 0].astype(int), r[:, 1].astype(int), r[:, 2]
        x = x[~wall[a] & ~wall[b]]
        tot += x.size
        neg += int((x < 0).sum())
        tiny += int((np.abs(x) < F_TINY).sum())
        zero += int((x == 0).sum())
        neg_abs.append(-x[x < 0])
    neg_abs = np.concatenate(neg_abs) if neg_abs else np.zeros(0)
    return tot, neg, tiny, zero, neg_abs


# ------------------------------------------------------------------ per scene
def analyse(scene):
    rd = run_dir(scene)
    con = xr.open_dataset(rd / "contacts.nc")
    cons = xr.open_dataset(rd / "constraints.nc")
    traj = open_traj(rd / "traj.nc")
    wall = traj["wall"].values.astype(bool)
    n_atoms = wall.size
    mobile_idx = np.flatnonzero(~wall)
    S = int(cons.attrs["samples_per_cycle"])
    W = int(cons.attrs["window_cycles"])
    N = mobile_idx.size
    out = {"scene": scene, "N": N, "rate": float(con.attrs["strain_rate"]),
           "transient": int(con.attrs["window_first_cycle"])}

    measured = cons["cbar_particle"].values.ravel()
    out["pdf"] = pdf_stats(measured, S)
    out["eta_break"] = float(cons["eta_break"].mean())
    out["eta_break_any"] = float(cons["eta_break_any"].mean())
    out["zbar"] = float(cons["z"].mean())

    variants = {k: [] for k in ("check", "fill1", "fill5", "wall", "bulk", "nonrattler")}
    n_start = n_start_absent = n_seen = n_seen_flicker = 0
    gap_len, gap_fn_before, gap_fn_mean, gap_wallside, gap_rattler = [], [], [], [], []
    all_fn = []
    n_mm_contacts_wallside = n_mm_contacts_rattler = 0
    n_mm = 0
    start_absent_len1_only = 0
    for c, pi, pj, present, force in cycle_tables(con, wall, S, W, n_atoms):
        mm = ~wall[pi] & ~wall[pj]
        wc = ~mm
        # particles touching a wall at some sample of the cycle
        touches_wall = np.zeros(n_atoms, bool)
        touches_wall[pi[wc]] = True
        touches_wall[pj[wc]] = True
        touches_wall &= ~wall
        # rattlers at the cycle start: < 2 contacts, wall contacts counted
        z0 = np.bincount(pi[present[:, 0]], minlength=n_atoms) + np.bincount(
            pj[present[:, 0]], minlength=n_atoms)
        rattler = (z0 < 2) & ~wall
        variants["check"].append(cbar_particle(pi, pj, present, S, n_atoms, mobile_idx, mm))
        variants["fill1"].append(cbar_particle(pi, pj, fill_gaps(present, 1), S, n_atoms,
                                               mobile_idx, mm))
        variants["fill5"].append(cbar_particle(pi, pj, fill_gaps(present, 5), S, n_atoms,
                                               mobile_idx, mm))
        everything = np.ones(pi.size, bool)
        cw = cbar_particle(pi, pj, present, S, n_atoms, mobile_idx, everything)
        variants["wall"].append(cw)
        bulk = ~touches_wall[mobile_idx]
        variants["bulk"].append(variants["check"][-1][bulk])
        variants["nonrattler"].append(variants["check"][-1][~rattler[mobile_idx]])

        P = present[mm]
        F = force[mm]
        qi, qj = pi[mm], pj[mm]
        n_mm += P.shape[0]
        side = touches_wall[qi] | touches_wall[qj]
        ratt = rattler[qi] | rattler[qj]
        n_mm_contacts_wallside += int(side.sum())
        n_mm_contacts_rattler += int(ratt.sum())
        started = P[:, 0]
        absent_some = ~P[:, 1:].all(axis=1)
        n_start += int(started.sum())
        n_start_absent += int((started & absent_some).sum())
        n_seen += P.shape[0]
        n_seen_flicker += int((~P.all(axis=1)).sum())
        rows, starts, lengths = gap_runs(P)
        gap_len.append(lengths)
        fb = F[rows, starts - 1]
        gap_fn_before.append(fb)
        with np.errstate(invalid="ignore"):
            gap_fn_mean.append(np.nanmean(np.where(P[rows], F[rows], np.nan), axis=1))
        gap_wallside.append(side[rows])
        gap_rattler.append(ratt[rows])
        all_fn.append(F[P])
        # contacts present at start, absent at some sample, all of whose gaps are
        # one-sample interior gaps (closing sample present)
        if rows.size:
            long_or_edge = np.zeros(P.shape[0], bool)
            long_or_edge[rows[lengths > 1]] = True
            only1 = started & absent_some & P[:, -1] & ~long_or_edge
            start_absent_len1_only += int(only1.sum())

    for k in variants:
        variants[k] = pdf_stats(np.concatenate(variants[k]), S)
    out["variants"] = variants
    gl = np.concatenate(gap_len)
    fb = np.concatenate(gap_fn_before)
    fm = np.concatenate(gap_fn_mean)
    allf = np.concatenate(all_fn)
    out["eta_any_recount"] = n_start_absent / n_start
    out["seen_flicker"] = n_seen_flicker / n_seen
    out["only_blips"] = start_absent_len1_only / max(n_start_absent, 1)
    out["n_gaps_per_cycle"] = gl.size / W
    out["n_mm_per_cycle"] = n_mm / W
    out["gap_len"] = {"1": float(np.mean(gl == 1)), "2-5": float(np.mean((gl >= 2) & (gl <= 5))),
                      "6-20": float(np.mean((gl >= 6) & (gl <= 20))),
                      ">20": float(np.mean(gl > 20)), "median": float(np.median(gl))}
    mean_f = float(allf.mean())
    out["fn_mean_over_Pd"] = mean_f / P_D
    out["fn_before_gap_median_over_mean"] = float(np.median(fb) / mean_f)
    out["fn_before_gap_lt_1e-2mean"] = float(np.mean(fb < 1e-2 * mean_f))
    out["fn_before_gap_lt_1e-6Pd"] = float(np.mean(fb < F_TINY))
    out["fn_of_gapped_contact_median_over_mean"] = float(np.nanmedian(fm) / mean_f)
    out["all_fn_lt_1e-2mean"] = float(np.mean(allf < 1e-2 * mean_f))
    out["all_fn_lt_1e-6Pd"] = float(np.mean(allf < F_TINY))
    out["gap_wallside"] = float(np.concatenate(gap_wallside).mean())
    out["contacts_wallside"] = n_mm_contacts_wallside / n_mm
    out["gap_rattler"] = float(np.concatenate(gap_rattler).mean())
    out["contacts_rattler"] = n_mm_contacts_rattler / n_mm
    out["rattler_fraction"] = float(cons["rattler_fraction"].mean())
    # Hertz overlap from |fn| (damping neglected) at the sample before a gap vs all,
    # with a typical R* = 0.25 cm (two small disks)
    out["delta_before_gap_median"] = float(np.median((fb / (KN * 0.5)) ** (2 / 3)))
    out["delta_all_median"] = float(np.median((allf / (KN * 0.5)) ** (2 / 3)))

    dumps = sorted((rd / "engine").glob("chunk*.samples.contacts"))
    if dumps:
        tot, neg, tiny, zero, neg_abs = signed_fn_census(dumps, n_atoms, wall)
        out["raw"] = dict(records=tot, neg=neg / tot, tiny=tiny / tot, zero=zero,
                          neg_median_over_mean=float(np.median(neg_abs) / mean_f)
                          if neg_abs.size else float("nan"))
    return out


# ------------------------------------------------------------------ replay
def replay(scene, cycles=2):
    """Continue the run from its final restart for ``cycles`` cycles, dumping at every
    sample the touching pairs with their signed normal force and distance (as the
    workflow does, plus ``dist``) and the positions of all atoms (to get the surface
    separation of a pair while it is not touching)."""
    rd = ROOT / layout.engine_dir(scene, **RUN)
    ins = sorted(rd.glob("chunk*.in"))[-1]
    restart = ins.with_suffix(".restart")
    con = xr.open_dataset(run_dir(scene) / "contacts.nc")
    spc = int(con.attrs["steps_per_cycle"])
    S = int(con.attrs["samples_per_cycle"])
    text = ins.read_text()
    end = int(re.search(r"steps \d+ to (\d+)\)", text).group(1))
    body = text.split("# ---- Stroboscopic output")[0]
    body = re.sub(r"read_restart\s+\S+", f"read_restart    {restart.name}", body)
    body += f"""
compute         rp all property/local patom1 patom2 cutoff radius
compute         rf all pair/local dist force p4 cutoff radius
dump            rd all local {spc // S} replay.dump c_rp[1] c_rp[2] c_rf[1] c_rf[2] c_rf[3]
dump_modify     rd format float %.12g
dump            ra all custom {spc // S} replay_atoms.dump id x y
dump_modify     ra sort id format float %.12g
run             {end + cycles * spc} upto
"""
    work = replay_dir(scene)
    work.mkdir(parents=True, exist_ok=True)
    shutil.copy(restart, work / restart.name)
    (work / "replay.in").write_text(body)
    subprocess.run(["lmp", "-in", "replay.in", "-log", "replay.log", "-screen", "none",
                    "-nocite"], cwd=work, check=True)


def _read_local(path, ncol):
    rows, s = [], -1
    with open(path) as fh:
        for line in fh:
            if line.startswith("ITEM: TIMESTEP"):
                s += 1
                continue
            parts = line.split()
            if len(parts) == ncol and parts[0] != "ITEM:":
                rows.append([s] + [float(x) for x in parts])
    return np.array(rows)


def analyse_replay(scene, cycles=2):
    work = replay_dir(scene)
    traj = open_traj(run_dir(scene) / "traj.nc")
    wall = traj["wall"].values.astype(bool)
    radius = traj["radius"].values
    n_atoms = wall.size
    con = xr.open_dataset(run_dir(scene) / "contacts.nc")
    S = int(con.attrs["samples_per_cycle"])
    loc = _read_local(work / "replay.dump", 5)
    atoms = _read_local(work / "replay_atoms.dump", 3)
    n_s = int(atoms[:, 0].max()) + 1
    xy = atoms[:, 2:4].reshape(n_s, n_atoms, 2)  # sorted by id
    s = loc[:, 0].astype(int)
    i = np.minimum(loc[:, 1], loc[:, 2]).astype(int) - 1
    j = np.maximum(loc[:, 1], loc[:, 2]).astype(int) - 1
    dist, fn = loc[:, 3], loc[:, 4]
    mm = ~wall[i] & ~wall[j]
    s, i, j, dist, fn = s[mm], i[mm], j[mm], dist[mm], fn[mm]
    res = {"records": int(s.size),
           "listed_with_overlap>0": float(np.mean(dist < radius[i] + radius[j])),
           "fn<0": float(np.mean(fn < 0)), "fn==0": float(np.mean(fn == 0))}
    z = fn == 0
    if z.any():
        res["overlap_of_fn==0_median"] = float(np.median(radius[i[z]] + radius[j[z]] - dist[z]))
    keys = i.astype(np.int64) * n_atoms + j
    uk, inv = np.unique(keys, return_inverse=True)
    pi, pj = uk // n_atoms, uk % n_atoms
    touching = np.zeros((uk.size, n_s), bool)
    FN = np.zeros((uk.size, n_s))
    touching[inv, s] = True
    FN[inv, s] = fn
    # surface separation of every such pair at every sample, from the positions
    d = np.linalg.norm(xy[:, pi] - xy[:, pj], axis=2).T  # (pairs, samples)
    H = d - radius[pi][:, None] - radius[pj][:, None]
    res["positions_agree_with_listing"] = float(np.mean((H < 0) == touching))
    lens, gap_max, ovl_before, fn_before = [], [], [], []
    for c in range(cycles):
        P = touching[:, c * S: c * S + S + 1]
        Hc = H[:, c * S: c * S + S + 1]
        Fc = FN[:, c * S: c * S + S + 1]
        r, st, ln = gap_runs(P)
        for rr, a0, l0 in zip(r, st, ln):
            lens.append(l0)
            gap_max.append(Hc[rr, a0:a0 + l0].max())
            ovl_before.append(-Hc[rr, a0 - 1])
            fn_before.append(Fc[rr, a0 - 1])
    lens, gap_max, ovl_before = map(np.array, (lens, gap_max, ovl_before))
    res["interior_gaps"] = int(lens.size)
    res["overlap_touching_median_cm"] = float(np.median(-H[touching]))
    for lab, sel in (("len1", lens == 1), ("len2-5", (lens >= 2) & (lens <= 5)),
                     ("len>5", lens > 5)):
        if sel.any():
            res[f"gap_{lab}"] = {
                "share": round(float(sel.mean()), 3),
                "max_separation_median_cm": float(np.median(gap_max[sel])),
                "max_separation_<1e-4cm": round(float(np.mean(gap_max[sel] < 1e-4)), 3),
                "max_separation_>1e-3cm": round(float(np.mean(gap_max[sel] > 1e-3)), 3),
                "overlap_before_median_cm": float(np.median(ovl_before[sel]))}
    return res


# ------------------------------------------------------------------ printing
def show(o):
    p = o["pdf"]
    print(f"\n=== {o['scene']}: N = {o['N']}, rate {o['rate']}, transient {o['transient']} "
          f"cycles, Z-bar(mobile) {o['zbar']:.3f}, rattlers {o['rattler_fraction']:.3f}")
    print(f"C-bar^i PDF (measured): mean {p['mean']:.3f} mode {p['mode']:.1f} "
          f"q10/50/90 {p['q10']:.2f}/{p['q50']:.2f}/{p['q90']:.2f}; integer {p['integer']:.3f}; "
          f"exactly 4 {p['exact'][4]:.3f}, 5 {p['exact'][5]:.3f}; within 0.05 of 4 "
          f"{p['near'][4]:.3f}, of 5 {p['near'][5]:.3f}")
    print(f"eta_break {o['eta_break']:.3f}  eta_break_any {o['eta_break_any']:.3f} "
          f"(recount {o['eta_any_recount']:.3f}); contacts seen in a cycle not present at "
          f"all S+1 samples {o['seen_flicker']:.3f}; of start contacts absent somewhere, "
          f"only 1-sample interior gaps {o['only_blips']:.3f}")
    g = o["gap_len"]
    print(f"interior gaps per cycle {o['n_gaps_per_cycle']:.0f} (mm contacts/cycle "
          f"{o['n_mm_per_cycle']:.0f}); length 1: {g['1']:.3f}, 2-5: {g['2-5']:.3f}, "
          f"6-20: {g['6-20']:.3f}, >20: {g['>20']:.3f}, median {g['median']:.0f}")
    print(f"<fn> = {o['fn_mean_over_Pd']:.3f} P d; fn before a gap: median "
          f"{o['fn_before_gap_median_over_mean']:.3f} <fn>, < 1e-2 <fn> "
          f"{o['fn_before_gap_lt_1e-2mean']:.3f}, < 1e-6 P d {o['fn_before_gap_lt_1e-6Pd']:.4f}; "
          f"gapped contacts' mean fn median {o['fn_of_gapped_contact_median_over_mean']:.3f} <fn>; "
          f"all records < 1e-2 <fn> {o['all_fn_lt_1e-2mean']:.4f}, < 1e-6 P d "
          f"{o['all_fn_lt_1e-6Pd']:.2e}")
    print(f"Hertz overlap estimate: before a gap median {o['delta_before_gap_median']:.2e} cm, "
          f"all {o['delta_all_median']:.2e} cm")
    print(f"gaps on contacts of wall-touching particles {o['gap_wallside']:.3f} "
          f"(their share of contacts {o['contacts_wallside']:.3f}); of rattlers "
          f"{o['gap_rattler']:.3f} ({o['contacts_rattler']:.3f})")
    if "raw" in o:
        r = o["raw"]
        print(f"raw dump: {r['records']} mm records, fn < 0 (damped, overlap > 0, counted "
              f"touching) {r['neg']:.4f}, |fn| < 1e-6 P d {r['tiny']:.2e}, fn == 0 {r['zero']}; "
              f"median |fn<0| {r['neg_median_over_mean']:.2e} <fn>")
    print("re-measured C-bar^i PDF: variant: mean mode integer exact4 exact5 near4 near5")
    for k, v in o["variants"].items():
        print(f"  {k:10s} {v['mean']:.3f} {v['mode']:.1f} {v['integer']:.3f} "
              f"{v['exact'][4]:.3f} {v['exact'][5]:.3f} {v['near'][4]:.3f} {v['near'][5]:.3f}")


def main(argv):
    do_replay = "--replay" in argv
    scenes = [a for a in argv if not a.startswith("--")]
    if not scenes:
        scenes = sorted(p.name for p in ROOT.glob(layout.scene_dir("pdf-*"))
                        if (run_dir(p.name) / "constraints.nc").exists())
    for scene in scenes:
        show(analyse(scene))
        if do_replay:
            if not (replay_dir(scene) / "replay.dump").exists():
                replay(scene)
            r = analyse_replay(scene)
            print("replay (2 cycles after the window, separations from positions):")
            for k, v in r.items():
                print(f"  {k}: {v}")


if __name__ == "__main__":
    main(sys.argv[1:])

#!/usr/bin/python3
"""Write results/REPORT.md: each claim of the paper beside our measurement.

    results/make_report.py [--runs results/runs] [--out results/REPORT.md] [--timing FILE]

Every number comes from the slim result files (results/slim_runs.py) of an analysed
ensemble run; the verdicts follow the fixed rules printed in the report, so rerunning on
other data rewrites them. --timing names the file regenerate.sh writes with the wall and
CPU time of the production runs.
"""
import argparse
import datetime
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from slimdata import load_runs  # noqa: E402

AGREE, DISAGREE, CANNOT = "agrees", "**disagrees**", "cannot tell"


def fmt(v, e=np.nan, f=".3g"):
    if v is None or not np.isfinite(v):
        return "n/a"
    s = f"{v:{f}}"
    if e is not None and np.isfinite(e):
        s += f" ± {e:.2g}"
    return s


ANGLE_TOL = 2.5  # degrees: the paper quotes its angles as round numbers read off the figures


def near(v, e, target, tol=0.0):
    """Verdict of v +- e against a target value: agreement within two standard errors (plus
    tol, the precision of the paper's own number)."""
    if v is None or not np.isfinite(v):
        return CANNOT + " (not measured)"
    if e is None or not np.isfinite(e) or e <= 0:
        return CANNOT + " (no error bar)"
    if abs(v - target) <= 2 * e + tol:
        return AGREE
    return DISAGREE + f" ({max(abs(v - target) - tol, 0) / e:.1f} s.e. beyond)"


class Report:
    def __init__(self):
        self.rows = []
        self.notes = []

    def claim(self, figure, paper, measured, ensemble, verdict):
        self.rows.append((figure, paper, measured, ensemble, verdict))


def strain_window(pt):
    """Mean over samples of the last strain of the load curve, in units of the sample's eps_f."""
    ends = [eps[-1] for eps, _, _ in pt.load_curves()]
    ef = pt["load"].attrs["eps_f"]
    return (float(np.mean(ends)), float(np.mean(ends)) / ef) if ends and ef > 0 else (np.nan, np.nan)


def load_claims(rep, runs):
    strain, pressure = runs.get("strain"), runs.get("pressure")
    if strain is None:
        rep.notes.append("No strain-controlled run: Fig. 3/4 claims not measured.")
        return
    p0, p4 = strain.point(0.0), strain.point(0.4)
    if p0 is None or p4 is None or not p0.has("load") or not p4.has("load"):
        return
    l0, l4 = p0["load"].attrs, p4["load"].attrs
    ens = f"N={p0.particles}, {l0['count']} + {l4['count']} samples"
    # Dilatancy: the volumetric strain of the steady state (last 20% of the strain range).
    v0, e0 = l0["steady_eps_v"], l0["steady_eps_v_err"]
    v4, e4 = l4["steady_eps_v"], l4["steady_eps_v_err"]
    ok = (v4 - v0 > 2 * np.hypot(e0, e4)) and abs(v0) < 0.25 * abs(v4)
    rep.claim("3a,b", "substantial dilatancy at μ = 0.4; almost no net volume change at μ = 0 "
              "(steady flow; the paper's ε_v axes differ tenfold. Rule: μ = 0.4 above μ = 0 by "
              "2 s.e., μ = 0 below a quarter of it)", f"steady ε_v: μ=0 {fmt(v0, e0)}; μ=0.4 {fmt(v4, e4)}", ens,
              AGREE if ok else DISAGREE)
    # Softening: the post-peak drop relative to the peak.
    d0, d4 = l0["drop"] / l0["sigma_f"], l4["drop"] / l4["sigma_f"]
    de0, de4 = l0["drop_err"] / l0["sigma_f"], l4["drop_err"] / l4["sigma_f"]
    ok = d4 - d0 > 2 * np.hypot(de0, de4)
    end, ratio = strain_window(p4)
    window = f"; the test stops at ε = {end:.3g} = {ratio:.2g} ε_f (μ = 0.4)"
    short = not (ratio >= 2.0)
    verdict = AGREE if ok else DISAGREE
    if short and not ok:
        verdict = CANNOT + " (the strain window ends before 2 ε_f: the softening is cut short)"
    rep.claim("3a,b", "softening after the peak at μ = 0.4, absent at μ = 0",
              f"(σ_f − σ_steady)/σ_f: μ=0 {fmt(d0, de0)}; μ=0.4 {fmt(d4, de4)}{window}", ens,
              verdict)
    drops = [(pt.mu, pt["load"].attrs["drop"] / pt["load"].attrs["sigma_f"],
              pt["load"].attrs["drop_err"] / pt["load"].attrs["sigma_f"])
             for pt in strain.points if pt.has("load")]
    mono = all(b[1] >= a[1] - 2 * np.hypot(a[2], b[2]) for a, b in zip(drops, drops[1:]))
    rep.claim("S (stress discontinuity)", "the overshoot grows with friction",
              "; ".join(f"μ={m:g}: {fmt(d, e, '.2f')}" for m, d, e in drops),
              f"N={p0.particles}, {p0.samples} samples per μ",
              AGREE if mono and drops[-1][1] > drops[0][1] else
              (CANNOT + " (the strain window ends before 2 ε_f)" if short else DISAGREE))
    if pressure is not None:
        q4 = pressure.point(0.4)
        if q4 is not None and q4.has("load"):
            lq = q4["load"].attrs
            dq, dqe = lq["drop"] / lq["sigma_f"], lq["drop_err"] / lq["sigma_f"]
            ok = dq - d4 > 2 * np.hypot(dqe, de4)
            qend, qratio = strain_window(q4)
            rep.claim("S (stress discontinuity)", "the overshoot grows with pressure (μ = 0.4)",
                      f"relative drop: p0={p4.p0:g} {fmt(d4, de4, '.2f')}; "
                      f"p0={q4.p0:g} {fmt(dq, dqe, '.2f')}; at p0={q4.p0:g} the test stops at "
                      f"{qratio:.2g} ε_f",
                      f"N={q4.particles}, {l4['count']} + {lq['count']} samples",
                      AGREE if ok else
                      (CANNOT + " (the strain window ends before 2 ε_f)" if qratio < 2 or short
                       else (CANNOT + " (difference below 2 s.e.)"
                             if abs(dq - d4) <= 2 * np.hypot(dqe, de4) else DISAGREE)))
    sf = "; ".join(f"μ={pt.mu:g}: {fmt(pt['load'].attrs['sigma_f'], pt['load'].attrs['sigma_f_err'], '.3g')}"
                   f" at ε_f {fmt(pt['load'].attrs['eps_f'], pt['load'].attrs['eps_f_err'], '.2g')}"
                   for pt in strain.points if pt.has("load"))
    rep.claim("3", "(no number in the paper) peak stress σ_f and strain ε_f", sf,
              f"N={p0.particles}, {p0.samples} samples per μ", "—")


def peaks_of(pt):
    pk = pt["correlation/peaks"].attrs
    if not pk["converged"]:
        return None
    return (pk["theta_peak1"], pk["theta_peak1_jackknife_err"], pk["theta_peak2"],
            pk["theta_peak2_jackknife_err"])


def nu_along(pt, theta):
    f = pt["correlation/fits"]
    t = f["theta"][:]
    i = int(np.argmin(np.abs(t - theta)))
    if abs(t[i] - theta) > 0.5:
        return np.nan, np.nan
    return f["nu"][i], f["bootstrap_sd"][i]


def correlation_claims(rep, runs):
    strain = runs.get("strain")
    if strain is None:
        return
    p0, p4 = strain.point(0.0), strain.point(0.4)
    for pt in (p0, p4):
        if pt is None or not pt.has("correlation"):
            rep.notes.append(f"No correlation at μ = {pt.mu if pt else '?'}.")
    if p0 is None or p4 is None or not p0.has("correlation") or not p4.has("correlation"):
        return

    def ens(pt):
        c = pt["correlation"].attrs
        return f"N={pt.particles}, {c['fields']} drops from {c['samples']} samples"

    pk0, pk4 = peaks_of(p0), peaks_of(p4)
    if pk0:
        rep.claim("4b,e", "μ = 0: four-fold pattern, lobes at 45° and 135°",
                  f"θ_peak = {fmt(pk0[0], pk0[1], '.1f')}°, {fmt(pk0[2], pk0[3], '.1f')}°",
                  ens(p0), f"45°: {near(pk0[0], pk0[1], 45, ANGLE_TOL)}; "
                  f"135°: {near(pk0[2], pk0[3], 135, ANGLE_TOL)}")
    c4 = p0["correlation/cos4"].attrs
    rep.claim("4b", "μ = 0: C(θ) ∝ −cos 4θ (quadrupole)",
              f"−cos 4θ amplitude {fmt(c4['amplitude'], c4['amplitude_jackknife_err'])}, "
              f"R² {c4['r2']:.2f}", ens(p0),
              AGREE if c4["amplitude"] > 2 * c4["amplitude_jackknife_err"] else
              (CANNOT + " (no error bar)" if not np.isfinite(c4["amplitude_jackknife_err"])
               else DISAGREE))
    if pk4:
        mc = 45 + np.degrees(np.arctan(0.4)) / 2
        rep.claim("4d,f", "μ = 0.4: maxima tilted to θ ≈ 60° (and 120°), not the Mohr-Coulomb "
                  f"{mc:.1f}°", f"θ_peak = {fmt(pk4[0], pk4[1], '.1f')}°, "
                  f"{fmt(pk4[2], pk4[3], '.1f')}°", ens(p4),
                  f"60°: {near(pk4[0], pk4[1], 60, ANGLE_TOL)}; "
                  f"120°: {near(pk4[2], pk4[3], 120, ANGLE_TOL)}; "
                  f"MC {mc:.1f}°: {near(pk4[0], pk4[1], mc)}")
    extra = runs.get("strain-mu0.4")
    xp = extra.point(0.4) if extra is not None else None
    if pk4 and xp is not None and xp.has("correlation") and peaks_of(xp):
        pkx = peaks_of(xp)
        rep.claim("4d,f", "μ = 0.4, second independent ensemble (other seed): θ ≈ 60°, 120°",
                  f"θ_peak = {fmt(pkx[0], pkx[1], '.1f')}°, {fmt(pkx[2], pkx[3], '.1f')}°",
                  ens(xp), f"60°: {near(pkx[0], pkx[1], 60, ANGLE_TOL)}; "
                  f"120°: {near(pkx[2], pkx[3], 120, ANGLE_TOL)}")
        comb = []
        for i in (0, 2):
            w = np.array([1 / pk4[i + 1] ** 2, 1 / pkx[i + 1] ** 2])
            v = np.array([pk4[i], pkx[i]])
            comb.append((float((w * v).sum() / w.sum()), float(1 / np.sqrt(w.sum()))))
        mc = 45 + np.degrees(np.arctan(0.4)) / 2
        rep.claim("4d,f", "μ = 0.4, both ensembles combined (inverse-variance weights): θ ≈ 60°, "
                  f"120°; Mohr-Coulomb {mc:.1f}°, {180 - mc:.1f}°",
                  f"θ_peak = {fmt(comb[0][0], comb[0][1], '.1f')}°, {fmt(comb[1][0], comb[1][1], '.1f')}°",
                  f"{ens(p4)} + {ens(xp)}",
                  f"60°: {near(comb[0][0], comb[0][1], 60, ANGLE_TOL)}; "
                  f"120°: {near(comb[1][0], comb[1][1], 120, ANGLE_TOL)}; "
                  f"MC: {near(comb[0][0], comb[0][1], mc)}, {near(comb[1][0], comb[1][1], 180 - mc)}")
    f = p0["correlation/fits"].attrs
    span = f["r_max"] / f["r_min"]
    short = span < 10
    rng = f"fit over r ∈ [{f['r_min']:.3g}, {f['r_max']:.3g}] (a factor {span:.1f})"
    for thetas, target, label, pt in (((45, 135), 2.0, "μ = 0: ν ≈ 2 along 45°, 135°", p0),
                                      ((0, 90), 1.0, "μ = 0: ν ≈ 1 along 0°, 90°", p0),
                                      ((60, 120), 1.0, "μ = 0.4: ν ≈ 1 along 60°, 120° at small "
                                       "and intermediate r (→ 2 farther)", p4)):
        vals = [nu_along(pt, t) for t in thetas]
        meas = "; ".join(f"{t}°: {fmt(v, e, '.2f')}" for t, (v, e) in zip(thetas, vals))
        verdict = ", ".join(near(v, e, target) for v, e in vals)
        if short:
            verdict = (CANNOT + f": the fit range is a factor {span:.1f} in r (the paper's: two "
                       f"decades); taken at face value: {verdict}")
        rep.claim("4a,c", label, meas + f"; {rng}; error: bootstrap over drops", ens(pt), verdict)
    # Mohr-Coulomb over the sweep.
    rows = []
    above = []
    for pt in strain.points:
        if not pt.has("correlation"):
            continue
        pk = peaks_of(pt)
        if pk is None:
            rows.append(f"μ={pt.mu:g}: no two-peak fit")
            continue
        mc = 45 + np.degrees(np.arctan(pt.mu)) / 2
        rows.append(f"μ={pt.mu:g}: {fmt(pk[0], pk[1], '.1f')}° vs {mc:.1f}°, "
                    f"{fmt(pk[2], pk[3], '.1f')}° vs {180 - mc:.1f}°")
        if pt.mu > 0 and np.isfinite(pk[1]) and np.isfinite(pk[3]):
            # Steeper than the Coulomb planes: peak 1 above 45 + phi/2, peak 2 below 135 - phi/2.
            above.append(min((pk[0] - mc) / pk[1], (180 - mc - pk[2]) / pk[3]))
    verdict = CANNOT
    if above:
        if all(a > 2 for a in above):
            verdict = AGREE
        elif any(a < -2 for a in above):
            verdict = DISAGREE
        else:
            verdict = CANNOT + " (within 2 s.e. of the MC plane at some μ)"
    rep.claim("S (Mohr-Coulomb)", "for μ > 0 the peaks are steeper than the Mohr-Coulomb planes "
              "(above 45° + φ/2 and below 135° − φ/2)",
              "; ".join(rows), f"N={p0.particles}, {p0.samples} samples per μ", verdict)


def avalanche_claims(rep, runs):
    stress = runs.get("stress")
    if stress is None:
        rep.notes.append("No stress-controlled run: Fig. 5/6 claims not measured.")
        return
    q0, q4 = stress.point(0.0), stress.point(0.4)
    if q0 is None or q4 is None or not q0.has("avalanches") or not q4.has("avalanches"):
        return

    def ens(pt):
        a = pt["avalanches"].attrs
        return f"N={pt.particles}, {a['avalanches']} avalanches in {a['series']} samples"

    def fits(pt):
        e = pt["avalanches/fit_exponential"].attrs
        p = pt["avalanches/fit_power_law"].attrs
        return e, p

    e0, pw0 = fits(q0)
    e4, pw4 = fits(q4)

    def r2(a):
        return a["r2_log"] if a["ok"] else np.nan

    m0 = (f"exp: Δ* = {fmt(e0.get('delta_star', np.nan), e0.get('delta_star_err', np.nan))}, "
          f"R² {fmt(r2(e0), None, '.2f')}; power law: α = "
          f"{fmt(pw0.get('exponent', np.nan), pw0.get('exponent_err', np.nan), '.2f')}, "
          f"R² {fmt(r2(pw0), None, '.2f')}")
    m4 = (f"power law: α = {fmt(pw4.get('exponent', np.nan), pw4.get('exponent_err', np.nan), '.2f')}, "
          f"R² {fmt(r2(pw4), None, '.2f')}; exp: R² {fmt(r2(e4), None, '.2f')}")
    few = q0["avalanches"].attrs["avalanches"] < 30 or q4["avalanches"].attrs["avalanches"] < 30
    v0 = (AGREE if r2(e0) > r2(pw0) else DISAGREE) if np.isfinite(r2(e0)) and np.isfinite(r2(pw0)) \
        else CANNOT + " (fit failed)"
    v4 = near(pw4.get("exponent", np.nan), pw4.get("exponent_err", np.nan), 2.0) \
        if pw4["ok"] else CANNOT + " (fit failed)"
    if few:
        v0, v4 = CANNOT + f" (too few avalanches; {v0})", CANNOT + f" (too few avalanches; {v4})"
    rep.claim("6a", "μ = 0: S_max grows exponentially towards failure, exp(−Δ/Δ*)", m0, ens(q0),
              v0 + " (rule: exponential R² above the power law's)")
    rep.claim("6b", "μ = 0.4: S_max diverges as Δ^−2", m4, ens(q4), v4)
    # Precursors early in the loading.
    frac = []
    for pt in (q0, q4):
        d = pt["avalanches/list/delta"][:]
        n = d.size
        frac.append((np.sum(d >= 0.5), n))
    if min(frac[0][1], frac[1][1]) < 10:
        verdict = CANNOT + " (fewer than 10 avalanches at one μ)"
    else:
        verdict = AGREE if frac[1][0] / frac[1][1] < frac[0][0] / frac[0][1] else DISAGREE
    rep.claim("6", "few or no precursors at 0.5 ≤ Δ < 1 for μ = 0.4; activity from the outset at "
              "μ = 0", f"avalanches with Δ ≥ 0.5: μ=0 {frac[0][0]} of {frac[0][1]}; "
              f"μ=0.4 {frac[1][0]} of {frac[1][1]}", f"{ens(q0)}; {ens(q4)}", verdict)


def damage_claims(rep, runs):
    stress = runs.get("stress")
    if stress is None:
        return
    q0, q4 = stress.point(0.0), stress.point(0.4)
    if q0 is None or q4 is None or not q0.has("damage") or not q4.has("damage"):
        return
    out = []
    for pt in (q0, q4):
        d = pt["damage"]
        D, De = d["D"][:], d["D_err"][:]
        delta = d["delta"][:]
        out.append((D, De, delta, d.attrs["g0"], d.attrs["g0_err"], d.attrs["samples"]))
    D0, De0, dl0, g00, g0e0, n0 = out[0]
    D4, De4, dl4, g04, g0e4, n4 = out[1]
    table0 = ", ".join(f"Δ={a:.2f}: {fmt(b, c, '.3f')}" for a, b, c in zip(dl0, D0, De0))
    table4 = ", ".join(f"Δ={a:.2f}: {fmt(b, c, '.3f')}" for a, b, c in zip(dl4, D4, De4))
    rep.claim("5a", "μ = 0: G stays on a plateau (D ≈ 0, healing)",
              f"G_0 = {fmt(g00, g0e0, '.4f')}; D: {table0}", f"N={q0.particles}, {n0} samples",
              near(D0[-1], De0[-1], 0.0) + " (rule: D at the highest level within 2 s.e. of 0)")
    # Levels are stored in increasing stress, so Delta decreases along the arrays.
    steps = np.diff(D4)
    step_err = np.hypot(De4[1:], De4[:-1])
    grows = D4[-1] > 2 * De4[-1] and bool(np.all(steps > -2 * step_err)) and D4[-1] > D4[0]
    rep.claim("5b", "μ = 0.4: D grows towards failure (progressive damage)",
              f"G_0 = {fmt(g04, g0e4, '.4f')}; D: {table4}", f"N={q4.particles}, {n4} samples",
              (AGREE if grows else DISAGREE) +
              " (rule: D at the highest level > 2 s.e., and no level below the previous by "
              "more than 2 s.e.)")


def observations(runs):
    """Facts of the data that qualify the table (counts and cross-checks), from the files."""
    out = ["## Observations", ""]
    strain, stress = runs.get("strain"), runs.get("stress")
    if strain is not None:
        for pt in strain.points:
            if not pt.has("strain"):
                out.append(f"- μ = {pt.mu:g}: no usable drops.")
                continue
            a = pt["strain"].attrs
            out.append(f"- μ = {pt.mu:g}: {a['drops_recorded']} stress drops above the snapshot "
                       f"threshold in {pt.samples} samples ({a['drops_recorded'] / pt.samples:.1f} "
                       f"per sample), {a['drops_used']} used for the correlations.")
    if stress is not None:
        for pt in stress.points:
            if not pt.has("avalanches"):
                continue
            a = pt["avalanches"]
            d = a["list/delta"][:]
            first = a["list/sigma_onset"][:] <= 1.5 * np.nanmax(a["series_info/stress_step"][:])
            late = d < 0.1
            out.append(f"- μ = {pt.mu:g}, stress control: {d.size} avalanches in "
                       f"{a.attrs['series']} ramps; {int(first.sum())} start on the first ramp "
                       f"interval (the barostat's start transient) and {int(late.sum())} within "
                       "Δ < 0.1 (the run-up to failure)." +
                       (" Most of them are therefore not isolated bursts over the noise floor "
                        "(see Fig. S1), and S_max(Δ) is not the paper's statistic of avalanches."
                        if (first | late).sum() > 0.5 * d.size else ""))
    if strain is not None and stress is not None:
        for mu in (0.0, 0.4):
            a, b = strain.point(mu), stress.point(mu)
            if a is None or b is None or not a.has("load") or not b.has("load"):
                continue
            sc = b["load/stress_controlled"].attrs
            out.append(f"- μ = {mu:g}: σ_f is {fmt(a['load'].attrs['sigma_f'], a['load'].attrs['sigma_f_err'])} "
                       f"under strain control and {fmt(sc['sigma_f'], sc['sigma_f_err'])} under stress "
                       "control (failure = strain rate above the protocol's threshold).")
    return out


def drop_rule(runs):
    """How grains analyze chose the drops, from what it recorded."""
    strain = runs.get("strain")
    pts = [p for p in strain.points if p.has("strain")] if strain else []
    if not pts:
        return "no drops"
    a = pts[0]["strain"].attrs
    if a.get("all_drops", 0):
        return "every recorded drop"
    f = float(a.get("yield_fraction", 1.0))
    if f >= 1.0:
        return "drops starting after the sample's smoothed peak strain ε_f"
    return (f"drops starting after the sample's stress first reached {f:g} σ_f: at μ = 0 the "
            "load curve is a plateau whose maximum falls late and at random")


def ensemble_section(runs, timing):
    lines = ["## Ensembles and run time", ""]
    lines.append("| file | scene | points (μ, p0) | samples per point | N | simulated wall time "
                 "(sum over samples, s) |")
    lines.append("|---|---|---|---|---|---|")
    total = 0.0
    for name, run in runs.items():
        pts = ", ".join(f"({p.mu:g}, {p.p0:g})" for p in run.points)
        wall = sum(float(p.wall.sum()) for p in run.points)
        total += wall
        n = {p.particles for p in run.points}
        spp = {p.samples for p in run.points}
        lines.append(f"| {name}.h5 | {run.attr('scene_source')} | {pts} | "
                     f"{', '.join(map(str, sorted(spp)))} | {', '.join(map(str, sorted(n)))} | "
                     f"{wall:.0f} |")
    lines.append("")
    lines.append(f"Sum of the per-sample wall times: {total:.0f} s ({total / 60:.1f} min). The runs "
                 "shared a 2-core machine with other sessions under `nice -n 10`, so a sample's "
                 "wall time is several times its CPU time; the CPU (user) times below are the "
                 "cost.")
    if timing and os.path.exists(timing):
        text = open(timing).read()
        user = sum(float(u) for u in re.findall(r"user ([0-9.]+) s", text))
        wall = sum(float(w) for w in re.findall(r"wall ([0-9.]+) s", text))
        lines += ["", f"Total of the production runs: {user:.0f} s of CPU (user, {user / 60:.1f} "
                  f"min) in {wall / 60:.0f} min of wall time (some runs overlapped)."]
        lines += ["", "Production runs (`/usr/bin/time`, from `results/runs/timing.txt`):", "",
                  "```"] + open(timing).read().strip().splitlines() + ["```"]
    prov = next(iter(runs.values()))
    lines += ["", f"Engine: `{prov.attr('grains_version')}`, build `{prov.attr('build')}`; "
              f"run created {prov.attr('created')}."]
    return lines


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", default=os.path.join(here, "runs"))
    ap.add_argument("--out", default=os.path.join(here, "REPORT.md"))
    ap.add_argument("--timing", default=os.path.join(here, "runs", "timing.txt"))
    a = ap.parse_args()
    runs = load_runs(a.runs)
    if not runs:
        raise SystemExit(f"make_report: no result files in {a.runs}")
    rep = Report()
    load_claims(rep, runs)
    correlation_claims(rep, runs)
    damage_claims(rep, runs)
    avalanche_claims(rep, runs)

    L = ["# Paper claims against our measurements", "",
         "<!-- Generated by results/make_report.py from results/runs/*.h5; do not edit by hand. "
         "Regenerate with results/regenerate.sh. -->", "",
         f"Generated {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC. "
         "The paper's statistics come from N = 6400 disks and 100+ samples per point; ours from "
         "the much smaller ensembles listed below, so every verdict is about *this* ensemble. "
         "Verdict rules: a value \"agrees\" with the paper's number when it lies within two "
         f"standard errors of it (angles: plus {ANGLE_TOL:g}°, as the paper quotes round angles); "
         "\"disagrees\" otherwise; \"cannot tell\" when there is no error "
         "bar (too few samples for a jackknife), too few events, or a fit range too short for an "
         "exponent. Errors: standard errors over samples (load, damage), jackknife over samples "
         "(θ_peak, cos 4θ amplitude), bootstrap over drops (ν), least-squares (S_max fits).", "",
         "| Fig. | paper's claim | measured | ensemble | verdict |", "|---|---|---|---|---|"]
    for row in rep.rows:
        L.append("| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |")
    L.append("")
    dis = [r for r in rep.rows if r[4].startswith(DISAGREE) or (DISAGREE in r[4] and
                                                                  not r[4].startswith(CANNOT))]
    cant = [r for r in rep.rows if r[4].startswith(CANNOT)]
    L += ["## Summary", ""]
    agree = [r for r in rep.rows if r not in dis and r not in cant and r[4] != "—"]
    L.append(f"{len(rep.rows)} rows: {len(agree)} agree, "
             f"{len(dis)} disagree at least in part, {len(cant)} cannot be decided with this "
             "ensemble.")
    if dis:
        L += ["", "Where we disagree with the paper:", ""]
        L += [f"- Fig. {r[0]}: {r[1]} — measured {r[2]}." for r in dis]
    if cant:
        L += ["", "Where the ensemble is too small (or the box too short) to tell:", ""]
        L += [f"- Fig. {r[0]}: {r[1]} — {r[4]}." for r in cant]
    L += [""] + observations(runs) + [""]
    if rep.notes:
        L += ["Notes:", ""] + [f"- {n}" for n in rep.notes] + [""]
    L += ensemble_section(runs, a.timing)
    L += ["", "## Methods (see docs/analysis.md)", "",
          "- Local strain: Falk-Langer best affine fit of particle displacements over each stress "
          "drop, Gaussian weight of width w = 2 d_s (area-weighted), grid spacing w/2; "
          "ε = (ε_xx − ε_yy)/2.",
          f"- Correlation: FFT autocovariance of each post-peak drop field ({drop_rule(runs)}), "
          "pooled over drops and samples and normalised by the "
          "pooled variance, C(0) = 1. Radial cuts by bilinear interpolation; C(θ) the mean over "
          "r ∈ [2w, L/4]; θ_peak from a two-Gaussian Levenberg-Marquardt fit; ν from log-log "
          "least squares over [2w, L/4].",
          "- Avalanches: forward-difference compliance dε/dσ on the imposed stress ramp; noise floor "
          "median + 5 × 1.4826 MAD per sample; S = Σ σ (dε/dσ) dσ over each run above the floor; "
          "S_max per log bin of Δ = 1 − σ_i/σ_f; fits over bins with 0.01 ≤ Δ ≤ 1.",
          "- Damage: G = half the slope of σ against ε over the last cycle of each level; G_0 the "
          "σ → 0 intercept of the three lowest levels; D = 1 − G/G_0 per sample, then mean ± s.e.",
          "", "Figures: `results/figures/` (drawn by results/make_figures.py).", ""]
    with open(a.out + ".tmp", "w") as f:
        f.write("\n".join(L))
    os.replace(a.out + ".tmp", a.out)
    print(f"make_report: wrote {a.out} ({len(rep.rows)} claims)")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Draw the paper's Figs. 3-6 and the supplementary figures from the slim result files.

    results/make_figures.py [--runs results/runs] [--out results/figures]

Inputs: strain.h5 (strain-controlled mu sweep with drop snapshots), stress.h5
(stress-controlled ramps and oscillations), pressure.h5 (load curves at another p0), each
analysed by `grains analyze` and slimmed by results/slim_runs.py. A figure whose data is
missing is skipped with a message, never drawn from made-up numbers.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from slimdata import load_runs  # noqa: E402

MU_LOW, MU_HIGH = 0.0, 0.4


def pm(value, err, f=".2f"):
    """value +- err for mathtext; the error left out when it is not finite."""
    return f"{value:{f}}" + (f"\\pm{err:.2g}" if np.isfinite(err) else "")


def title_of(pt, extra=""):
    return f"$\\mu={pt.mu:g}$, $p_0={pt.p0:g}$, N={pt.particles}, {pt.samples} samples{extra}"


def two_gaussians(theta, g):
    a = g.attrs
    out = np.full_like(theta, a["baseline"], dtype=float)
    for k in ("1", "2"):
        d = (theta - a["theta_peak" + k] + 90.0) % 180.0 - 90.0
        out += a["amplitude" + k] * np.exp(-d**2 / (2.0 * a["width" + k] ** 2))
    return out


def draw_strain_map(ax, pt, which="typical"):
    g = pt[f"strain/{which}"]
    shear = g["shear"][:]
    snap = g["snapshot"]
    lx, ly = snap.attrs["lx_start"], snap.attrs["ly_start"]
    lim = np.nanpercentile(np.abs(shear), 99)
    im = ax.imshow(shear, origin="lower", extent=[0, lx, 0, ly], cmap="RdBu_r", vmin=-lim,
                   vmax=lim, interpolation="bilinear")
    # Nonaffine displacements over the drop, as the paper's arrows.
    x0, y0 = snap["x_start"][:], snap["y_start"][:]
    ex = snap.attrs["lx_end"] / lx - 1.0
    ey = snap.attrs["ly_end"] / ly - 1.0
    ux = snap["x_end"][:] - x0 - ex * x0
    uy = snap["y_end"][:] - y0 - ey * y0
    xs, ys = np.mod(x0, lx), np.mod(y0, ly)
    sel = np.arange(0, xs.size, 2)
    ax.quiver(xs[sel], ys[sel], ux[sel], uy[sel], angles="xy", scale_units="xy",
              scale=np.percentile(np.hypot(ux, uy), 95) / 1.5, width=0.002, color="k", alpha=0.6)
    ax.set_xlim(0, lx)
    ax.set_ylim(0, ly)
    ax.set_aspect("equal")
    drop = g.attrs["sigma_start"] - g.attrs["sigma_end"]
    ax.set_title(f"$\\epsilon(\\vec r)$, $\\mu={pt.mu:g}$: {which} drop at "
                 f"$\\epsilon={g.attrs['eps_start']:.3f}$, $\\Delta\\sigma={drop:.2g}$", fontsize=8)
    return im


def fig3(runs, out):
    run = runs.get("strain")
    if run is None:
        return print("make_figures: no strain.h5, skipping Fig. 3")
    fig, axes = plt.subplots(2, 2, figsize=(10, 8.5))
    for col, mu in enumerate((MU_LOW, MU_HIGH)):
        pt = run.point(mu)
        if pt is None:
            continue
        ax = axes[0, col]
        twin = ax.twinx()
        for k, (eps, sig, epsv) in enumerate(pt.load_curves()):
            lw, a = (1.2, 1.0) if k == 0 else (0.6, 0.35)
            ax.plot(eps, sig, "k-", lw=lw, alpha=a)
            twin.plot(eps, epsv, "r-", lw=lw, alpha=a)
        ax.set_xlabel("$\\epsilon$")
        ax.set_ylabel("$\\sigma$")
        twin.set_ylabel("$\\epsilon_v$", color="r")
        twin.tick_params(axis="y", colors="r")
        ax.set_title(title_of(pt), fontsize=9)
        if pt.has("strain"):
            im = draw_strain_map(axes[1, col], pt)
            fig.colorbar(im, ax=axes[1, col], shrink=0.8)
    fig.suptitle("Fig. 3: strain-controlled load curves (black $\\sigma$, red $\\epsilon_v$; "
                 "bold: sample 0) and the local shear strain of a typical post-peak drop", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig3_load_curves_strain_maps.png"), dpi=130)
    plt.close(fig)


def radial_panel(ax, pt, angles):
    c = pt["correlation"]
    r = c["radial/r"][:]
    thetas = c["radial/theta"][:]
    cuts = c["radial/c"][:]
    fits = c["fits"]
    ft = fits["theta"][:]
    markers = ["D", "o", "^", "s", "v", "p"]
    for j, want in enumerate(angles):
        i = int(np.argmin(np.abs(thetas - want)))
        shift = 10.0 ** (-j)  # curves shifted for clarity, as in the paper
        y = np.abs(cuts[i]) * shift
        ok = (r > 0) & np.isfinite(y) & (y > 0)
        ax.loglog(r[ok], y[ok], markers[j % len(markers)], ms=3,
                  label=f"$\\theta={thetas[i]:.0f}^\\circ$" + (" ($-C$)" if np.nanmean(
                      cuts[i][(r >= fits.attrs['r_min']) & (r <= fits.attrs['r_max'])]) < 0 else ""))
        fi = int(np.argmin(np.abs(ft - thetas[i])))
        nu, amp = fits["nu"][fi], fits["amplitude"][fi]
        if np.isfinite(nu) and abs(ft[fi] - thetas[i]) < 0.5:
            rr = np.geomspace(fits.attrs["r_min"], fits.attrs["r_max"], 20)
            sd = fits["bootstrap_sd"][fi]
            ax.loglog(rr, abs(amp) * rr ** (-nu) * shift, "k--", lw=0.8)
            ax.text(rr[-1] * 1.05, abs(amp) * rr[-1] ** (-nu) * shift,
                    f"$\\nu={pm(nu, sd)}$", fontsize=7)
    ax.axvspan(fits.attrs["r_min"], fits.attrs["r_max"], color="0.9", zorder=-1)
    ax.set_xlabel("$r$ ($d_s$)")
    ax.set_ylabel("$|C_\\epsilon(r)|$ (shifted)")
    ax.legend(fontsize=7)


def angular_panel(ax, pt):
    c = pt["correlation"]
    th = c["angular/theta"][:]
    cc = c["angular/c"][:]
    ax.plot(th, cc, "ko", ms=2.5, label="$C_\\epsilon(\\theta)$")
    c4 = c["cos4"].attrs
    ax.plot(th, c4["mean"] - c4["amplitude"] * np.cos(np.radians(4 * th)), "r--",
            label=f"$-\\cos 4\\theta$ fit, amplitude {c4['amplitude']:.3g}")
    if c["peaks"].attrs["converged"]:
        ax.plot(th, two_gaussians(th, c["peaks"]), "b-", lw=0.8, label="two Gaussians")
        for k in ("1", "2"):
            ax.axvline(c["peaks"].attrs["theta_peak" + k], color="b", ls=":", lw=0.8)
    ax.set_xlabel("$\\theta$ (deg)")
    ax.set_ylabel("$C_\\epsilon(\\theta)$")
    ax.set_xticks([0, 45, 90, 135, 180])
    a = c["angular"].attrs
    ax.set_title(f"averaged over $r\\in[{a['r_min']:.3g}, {a['r_max']:.3g}]$", fontsize=8)
    ax.legend(fontsize=7)


def map_panel(ax, fig, pt):
    c = pt["correlation"]
    m = c["map"]
    vals = m[:]
    ny, nx = vals.shape
    hx, hy = m.attrs["hx"], m.attrs["hy"]
    ext = [-(nx // 2) * hx, (nx - nx // 2) * hx, -(ny // 2) * hy, (ny - ny // 2) * hy]
    lim = np.nanpercentile(np.abs(vals), 99.5)
    lim = min(lim, 0.3)
    im = ax.imshow(vals, origin="lower", extent=ext, cmap="RdBu_r", vmin=-lim, vmax=lim)
    if c["peaks"].attrs["converged"]:
        rr = 0.5 * min(ext[1], ext[3])
        for k in ("1", "2"):
            t = np.radians(c["peaks"].attrs["theta_peak" + k])
            ax.plot([-rr * np.cos(t), rr * np.cos(t)], [-rr * np.sin(t), rr * np.sin(t)], "k--",
                    lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("$\\Delta x$")
    ax.set_ylabel("$\\Delta y$")
    fig.colorbar(im, ax=ax, shrink=0.8)


def fig4(runs, out):
    run = runs.get("strain")
    if run is None:
        return print("make_figures: no strain.h5, skipping Fig. 4")
    fig, axes = plt.subplots(2, 3, figsize=(14, 8.5))
    for row, (mu, angles) in enumerate(((MU_LOW, (0, 45, 90, 135)), (MU_HIGH, (0, 60, 90, 120)))):
        pt = run.point(mu)
        if pt is None or not pt.has("correlation"):
            continue
        c = pt["correlation"]
        radial_panel(axes[row, 0], pt, angles)
        axes[row, 0].set_title(title_of(pt, f", {c.attrs['fields']} drops"), fontsize=8)
        angular_panel(axes[row, 1], pt)
        map_panel(axes[row, 2], fig, pt)
        axes[row, 2].set_title(f"$C_\\epsilon(\\vec r)$, $\\mu={mu:g}$", fontsize=9)
    fig.suptitle("Fig. 4: strain correlations of post-peak drops (top $\\mu=0$, bottom "
                 "$\\mu=0.4$); grey band: power-law fit range", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig4_correlations.png"), dpi=130)
    plt.close(fig)


def fig5(runs, out):
    run = runs.get("stress")
    if run is None:
        return print("make_figures: no stress.h5, skipping Fig. 5")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, mu in zip(axes, (MU_LOW, MU_HIGH)):
        pt = run.point(mu)
        if pt is None or not pt.has("damage"):
            continue
        d = pt["damage"]
        sg, G = d["sample_sigma"][:], d["sample_G"][:]
        for k in range(sg.shape[0]):
            ax.plot(sg[k], G[k], ".", color="0.6", ms=4)
        ax.errorbar(d["sigma"][:], d["G"][:], xerr=d["sigma_err"][:], yerr=d["G_err"][:], fmt="ko-",
                    ms=4, capsize=2, label="mean $\\pm$ s.e.")
        g0 = d.attrs["g0"]
        ax.axhline(g0, color="b", ls="--", lw=0.8, label=f"$G_0={pm(g0, d.attrs['g0_err'], '.4f')}$")
        ax.set_xlabel("$\\sigma$")
        ax.set_ylabel("$G$")
        ax.set_xlim(left=0)
        ax.set_title(title_of(pt), fontsize=9)
        ax.legend(fontsize=7, loc="lower left")
        ins = ax.inset_axes([0.6, 0.55, 0.37, 0.4])
        ins.errorbar(d["delta"][:], d["D"][:], yerr=d["D_err"][:], fmt="ro-", ms=3, capsize=2)
        ins.set_xlabel("$\\Delta$", fontsize=7)
        ins.set_ylabel("$D$", fontsize=7)
        ins.tick_params(labelsize=6)
    fig.suptitle("Fig. 5: shear modulus from the oscillation loops against the mean stress; "
                 "inset: damage $D=1-G/G_0$ against $\\Delta=1-\\sigma/\\sigma_f$", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig5_damage.png"), dpi=130)
    plt.close(fig)


def fig6(runs, out):
    run = runs.get("stress")
    if run is None:
        return print("make_figures: no stress.h5, skipping Fig. 6")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, mu in zip(axes, (MU_LOW, MU_HIGH)):
        pt = run.point(mu)
        if pt is None or not pt.has("avalanches"):
            continue
        a = pt["avalanches"]
        size = a["list/size"][:]
        delta = a["list/delta"][:]
        ax.semilogy(1.0 - delta, size, "k.", ms=3, label=f"{size.size} avalanches")
        x = np.linspace(0.0, 0.999, 400)
        e = a["fit_exponential"].attrs
        if e["ok"]:
            ax.semilogy(x, e["amplitude"] * np.exp(-(1.0 - x) / e["delta_star"]), "r-",
                        label=f"$S_{{max}}\\propto e^{{-\\Delta/\\Delta^*}}$, $\\Delta^*={e['delta_star']:.3g}$, "
                              f"$R^2={e['r2_log']:.2f}$")
        p = a["fit_power_law"].attrs
        if p["ok"]:
            ax.semilogy(x, p["amplitude"] * (1.0 - x) ** (-p["exponent"]), "b--",
                        label=f"$S_{{max}}\\propto\\Delta^{{-\\alpha}}$, $\\alpha={pm(p['exponent'], p['exponent_err'])}$, $R^2={p['r2_log']:.2f}$")
        if size.size:
            ax.set_ylim(size.min() / 3, size.max() * 30)
        ax.set_xlabel("$\\sigma/\\sigma_f$")
        ax.set_ylabel("$S$")
        ax.set_title(title_of(pt), fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
        b = a["bins"]
        ok = b["count"][:] > 0
        ins = ax.inset_axes([0.62, 0.1, 0.35, 0.35])
        mid = b["delta_mid"][:][ok]
        ins.loglog(mid, b["max_size"][:][ok], "rs", ms=3, label="$S_{max}$")
        ins.loglog(mid, b["mean_size"][:][ok], "ko", ms=3, label="$\\langle S\\rangle$")
        ins.set_xlabel("$\\Delta$", fontsize=7)
        ins.tick_params(labelsize=6)
        ins.legend(fontsize=6)
    fig.suptitle("Fig. 6: avalanche sizes before failure under stress control", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig6_avalanches.png"), dpi=130)
    plt.close(fig)


def fig_s1(runs, out):
    run = runs.get("stress")
    if run is None:
        return print("make_figures: no stress.h5, skipping Fig. S1")
    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    for col, mu in enumerate((MU_LOW, MU_HIGH)):
        pt = run.point(mu)
        if pt is None or pt.stress_ramp() is None or not pt.has("avalanches"):
            continue
        t, eps, _ = pt.stress_ramp()
        info = pt["avalanches/series_info"]
        sf = info["sigma_f"][0]
        sigma = sf * (t - t[0]) / (t[-1] - t[0])  # the imposed ramp, as grains analyze
        comp = np.diff(eps) / np.diff(sigma)
        mid = 0.5 * (sigma[1:] + sigma[:-1])
        axes[0, col].plot(sigma, eps, "k-", lw=0.8)
        axes[0, col].set_xlabel("$\\sigma$")
        axes[0, col].set_ylabel("$\\epsilon$")
        axes[0, col].set_title(title_of(pt, ", sample 0"), fontsize=9)
        axes[1, col].semilogy(mid, np.where(comp > 0, comp, np.nan), "k-", lw=0.5)
        axes[1, col].axhline(info["threshold"][0], color="r", ls="--",
                             label="noise floor: median + 5 x 1.4826 MAD")
        axes[1, col].axhline(info["baseline"][0], color="b", ls=":", label="median")
        s0 = pt["avalanches/list/sample"][:] == info["sample"][0]
        on = pt["avalanches/list/sigma_onset"][:][s0]
        axes[1, col].plot(on, np.full(on.size, info["threshold"][0] * 3), "rv", ms=4,
                          label="avalanche onsets $\\sigma_i$")
        axes[1, col].set_xlabel("$\\sigma$")
        axes[1, col].set_ylabel("$d\\epsilon/d\\sigma$")
        axes[1, col].legend(fontsize=7)
    fig.suptitle("Supplementary Fig. S1: stress-controlled ramp, strain and compliance", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "figS1_stress_control.png"), dpi=130)
    plt.close(fig)


def normalised_mean(curves, grid):
    """Mean of sigma/sigma_f against eps/eps_f over samples (each by its own peak)."""
    ys = []
    for eps, sig, _ in curves:
        k = int(np.argmax(np.convolve(sig, np.ones(5) / 5, mode="same")))
        if eps[k] <= 0 or sig[k] <= 0:
            continue
        ys.append(np.interp(grid, eps / eps[k], sig / sig[k], right=np.nan))
    if not ys:
        return None
    ys = np.array(ys)
    # Only where every sample has data: a mean over a changing set of samples jumps.
    return np.where(np.isfinite(ys).all(axis=0), ys.mean(axis=0), np.nan)


def fig_s_load(runs, out):
    strain, pressure = runs.get("strain"), runs.get("pressure")
    if strain is None:
        return print("make_figures: no strain.h5, skipping the normalised load curves")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    grid = np.linspace(0.0, 3.0, 300)
    for pt in [strain.point(MU_HIGH)] + ([pressure.point(MU_HIGH)] if pressure else []):
        if pt is None:
            continue
        y = normalised_mean(pt.load_curves(), grid)
        if y is not None:
            axes[0].plot(grid, y, label=f"$p_0={pt.p0:g}$ ({pt.samples} samples)")
    axes[0].set_title(f"$\\mu={MU_HIGH:g}$ at two pressures", fontsize=9)
    for pt in strain.points:
        y = normalised_mean(pt.load_curves(), grid)
        if y is not None:
            axes[1].plot(grid, y, label=f"$\\mu={pt.mu:g}$ ({pt.samples} samples)")
    if pressure:
        for pt in pressure.points:
            y = normalised_mean(pt.load_curves(), grid)
            if y is not None:
                axes[1].plot(grid, y, ":", label=f"$\\mu={pt.mu:g}$, $p_0={pt.p0:g}$")
    axes[1].set_title(f"$p_0={strain.points[0].p0:g}$ over the friction sweep", fontsize=9)
    for ax in axes:
        ax.set_xlabel("$\\bar\\epsilon=\\epsilon/\\epsilon_f$")
        ax.set_ylabel("$\\bar\\sigma=\\sigma/\\sigma_f$ (sample mean)")
        ax.legend(fontsize=7)
    fig.suptitle("Supplementary: normalised load curves (stress discontinuity)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "figS_load_normalised.png"), dpi=130)
    plt.close(fig)


def fig_s_mohr(runs, out):
    run = runs.get("strain")
    if run is None:
        return print("make_figures: no strain.h5, skipping the Mohr-Coulomb figure")
    pts = [p for p in run.points if p.has("correlation")]
    fig = plt.figure(figsize=(4 + 3 * len(pts), 7))
    ax = plt.subplot2grid((2, max(1, len(pts))), (0, 0), colspan=max(1, len(pts)))
    phi = np.linspace(0, 35, 50)
    ax.plot(phi, 45 + phi / 2, "k-.", label="$45^\\circ+\\phi/2$")
    ax.plot(phi, 135 - phi / 2, "k-.", label="$135^\\circ-\\phi/2$")
    for pt in pts:
        pk = pt["correlation/peaks"].attrs
        if not pk["converged"]:
            continue
        ph = np.degrees(np.arctan(pt.mu))
        for k in ("1", "2"):
            err = pk["theta_peak" + k + "_jackknife_err"]
            ax.errorbar(ph, pk["theta_peak" + k], yerr=err if np.isfinite(err) else None, fmt="ro",
                        capsize=3)
    extra = runs.get("strain-mu0.4")
    for pt in (extra.points if extra is not None else []):
        if not pt.has("correlation") or not pt["correlation/peaks"].attrs["converged"]:
            continue
        pk = pt["correlation/peaks"].attrs
        for k in ("1", "2"):
            err = pk["theta_peak" + k + "_jackknife_err"]
            ax.errorbar(np.degrees(np.arctan(pt.mu)) + 0.4, pk["theta_peak" + k],
                        yerr=err if np.isfinite(err) else None, fmt="bs", capsize=3,
                        label="second ensemble" if k == "1" else None)
    ax.set_xlabel("$\\phi=\\tan^{-1}\\mu$ (deg)")
    ax.set_ylabel("$\\theta_{peak}$ (deg)")
    ax.set_title("peaks of $C_\\epsilon(\\theta)$ (two-Gaussian fit; error bars: jackknife over "
                 "samples)", fontsize=9)
    ax.legend(fontsize=7)
    for j, pt in enumerate(pts):
        a = plt.subplot2grid((2, len(pts)), (1, j))
        c = pt["correlation"]
        th = c["angular/theta"][:]
        a.plot(th, c["angular/c"][:], "k.", ms=2)
        if c["peaks"].attrs["converged"]:
            a.plot(th, two_gaussians(th, c["peaks"]), "r--", lw=0.8)
        ph = np.degrees(np.arctan(pt.mu))
        a.set_title(f"$\\mu={pt.mu:g}$ ($\\phi={ph:.0f}^\\circ$), {c.attrs['fields']} drops",
                    fontsize=8)
        a.set_xticks([0, 45, 90, 135, 180])
        a.set_xlabel("$\\theta$")
    fig.suptitle("Supplementary: Mohr-Coulomb test of the correlation peaks", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "figS_mohr_coulomb.png"), dpi=130)
    plt.close(fig)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", default=os.path.join(here, "runs"))
    ap.add_argument("--out", default=os.path.join(here, "figures"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    runs = load_runs(a.runs)
    if not runs:
        raise SystemExit(f"make_figures: no result files in {a.runs}")
    for draw in (fig3, fig4, fig5, fig6, fig_s1, fig_s_load, fig_s_mohr):
        draw(runs, a.out)
    print(f"make_figures: wrote {len(os.listdir(a.out))} figures to {a.out}")


if __name__ == "__main__":
    main()

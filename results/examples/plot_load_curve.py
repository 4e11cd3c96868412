#!/usr/bin/python3
"""Plot the load curves of a grains result file: shear stress sigma/p0 against shear strain
eps for every sample, from the rows its biaxial protocol recorded, with the peak marked.

    results/examples/plot_load_curve.py RUN.h5 [--out load_curve.png] [--point P]

Works on a finished result file and on the live file of a run in progress
(RUN.h5.parts/live.h5). The layout is in docs/hdf5-layout.md. Prints one line per sample:
index, rows plotted, sigma_f and eps_f as stored by the protocol.
"""
import argparse
import sys

import h5py
import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt  # noqa: E402

BIAXIAL = ("biaxial_strain", "biaxial_stress")


def sample_groups(f, point):
    """The sample groups of the file (or of one sweep point), in index order."""
    if "points" in f:
        if point is None:
            sys.exit(f"{f.filename}: a sweep; choose a point with --point "
                     f"(0..{len(f['points']) - 1})")
        root = f[f"points/{point}/samples"]
    elif "samples" in f:
        root = f["samples"]
    else:
        return []
    return [root[k] for k in sorted(root, key=int)]


def biaxial_protocol(sample):
    """(index, group) of the sample's first biaxial protocol, or None."""
    for name in sorted(sample["protocols"], key=lambda n: int(n.split("_", 1)[0])):
        index, kind = name.split("_", 1)
        if kind in BIAXIAL:
            return int(index), sample["protocols"][name]
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("file", help="grains result file (HDF5)")
    parser.add_argument("--out", default="load_curve.png", help="image to write")
    parser.add_argument("--point", type=int, help="sweep point (sweeps only)")
    args = parser.parse_args()

    with h5py.File(args.file, "r") as f:
        samples = sample_groups(f, args.point)
        if not samples:
            sys.exit(f"{args.file}: no samples (yet)")
        fig, ax = plt.subplots(figsize=(5, 3.5), constrained_layout=True)
        for s in samples:
            found = biaxial_protocol(s)
            if found is None:
                sys.exit(f"{args.file}: sample {s.attrs['index']} ran no biaxial protocol")
            index, protocol = found
            series = s["series"]
            rows = series["protocol"][:] == index
            eps, sigma = series["eps"][:][rows], series["sigma"][:][rows]
            p0 = s.attrs["p0"]
            sigma_f, eps_f = protocol.attrs["sigma_f"], protocol.attrs["eps_f"]
            line, = ax.plot(eps, sigma / p0, lw=1, label=f"sample {s.attrs['index']}")
            ax.plot([eps_f], [sigma_f / p0], "o", ms=4, color=line.get_color())
            print(f"sample {s.attrs['index']}: {rows.sum()} rows, "
                  f"sigma_f {sigma_f!r}, eps_f {eps_f!r}")
        ax.set_xlabel(r"shear strain $\varepsilon$")
        ax.set_ylabel(r"$\sigma / p_0$")
        ax.set_title(f"{args.file}: mu = {samples[0].attrs['mu']:g}", fontsize=9)
        if len(samples) <= 8:
            ax.legend(fontsize=7)
        fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

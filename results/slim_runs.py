#!/usr/bin/python3
"""Copy what the figures and the report need out of analysed grains run files.

    results/slim_runs.py RUN.h5 [RUN.h5 ...] --out results/runs

A run file holds every drop snapshot and every recorded row (tens of MB); the slim copy
keeps the provenance (root attributes), the whole /analysis group written by
`grains analyze`, per-sample timings, and, per sweep point, the load curves of the
strain-controlled samples and the stress ramp of the first stress-controlled sample (float32).
"""
import argparse
import os

import h5py
import numpy as np


def protocol_rows(sample, kind):
    """Index of the series rows of the first protocol of `kind`, or None."""
    if "protocols" not in sample:
        return None
    for name, group in sample["protocols"].items():
        if group.attrs.get("kind") == kind:
            index = int(name.split("_", 1)[0])
            return np.flatnonzero(sample["series/protocol"][:] == index)
    return None


def slim(path, out_dir):
    name = os.path.basename(path)
    dest = os.path.join(out_dir, name)
    tmp = dest + ".tmp"
    with h5py.File(path, "r") as src, h5py.File(tmp, "w") as out:
        if "analysis" not in src:
            raise SystemExit(f"{path}: no /analysis (run grains analyze first)")
        for key, value in src.attrs.items():
            out.attrs[key] = value
        src.copy("analysis", out)
        for p, point in src["analysis/points"].items():
            samples = src[point.attrs["source"]]
            g = out.create_group(f"runinfo/points/{p}")
            keys = sorted(samples.keys(), key=int)
            g["sample"] = np.array([int(k) for k in keys])
            g["wall_seconds"] = np.array([samples[k].attrs["wall_seconds"] for k in keys])
            g["steps"] = np.array([samples[k].attrs["steps"] for k in keys])
            g["particles"] = np.array([samples[k]["final/radius"].shape[0] for k in keys])
            stress_done = False
            for k in keys:
                s = samples[k]
                rows = protocol_rows(s, "biaxial_strain")
                if rows is not None and rows.size:
                    lg = out.create_group(f"series/points/{p}/strain/{k}")
                    for col in ("eps", "sigma", "eps_v"):
                        lg.create_dataset(col, data=s["series/" + col][rows].astype(np.float32),
                                          compression="gzip")
                rows = protocol_rows(s, "biaxial_stress")
                if rows is not None and rows.size and not stress_done:
                    sg = out.create_group(f"series/points/{p}/stress/{k}")
                    for col in ("time", "eps", "sigma"):
                        sg.create_dataset(col, data=s["series/" + col][rows], compression="gzip")
                    stress_done = True
    os.replace(tmp, dest)
    return dest


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    for run in a.runs:
        dest = slim(run, a.out)
        print(f"slim_runs: {run} -> {dest} ({os.path.getsize(dest) / 1e6:.2f} MB)")


if __name__ == "__main__":
    main()

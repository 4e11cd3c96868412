"""Reading the slim result files (results/slim_runs.py) for the figures and the report."""
import glob
import os

import h5py
import numpy as np


class Point:
    """One sweep point of an analysed run: mu, p0 and its /analysis groups."""

    def __init__(self, f, p):
        self.file = f
        self.index = p
        self.g = f[f"analysis/points/{p}"]
        self.mu = float(self.g.attrs["mu"])
        self.p0 = float(self.g.attrs["p0"])
        self.samples = int(self.g.attrs["samples"])
        info = f.get(f"runinfo/points/{p}")
        self.wall = np.asarray(info["wall_seconds"]) if info is not None else np.array([])
        self.particles = int(info["particles"][0]) if info is not None else 0

    def has(self, what):
        return what in self.g

    def __getitem__(self, key):
        return self.g[key]

    def attr(self, path, name, default=np.nan):
        if path not in self.g:
            return default
        return self.g[path].attrs.get(name, default)

    def load_curves(self):
        """[(eps, sigma, eps_v)] of the strain-controlled samples."""
        g = self.file.get(f"series/points/{self.index}/strain")
        if g is None:
            return []
        return [(g[k]["eps"][:], g[k]["sigma"][:], g[k]["eps_v"][:])
                for k in sorted(g.keys(), key=int)]

    def stress_ramp(self):
        """(time, eps, sigma) of the first stress-controlled sample, or None."""
        g = self.file.get(f"series/points/{self.index}/stress")
        if g is None:
            return None
        k = sorted(g.keys(), key=int)[0]
        return g[k]["time"][:], g[k]["eps"][:], g[k]["sigma"][:]


class Run:
    def __init__(self, path):
        self.path = path
        self.name = os.path.splitext(os.path.basename(path))[0]
        self.f = h5py.File(path, "r")
        pts = sorted(self.f["analysis/points"].keys(), key=int)
        self.points = [Point(self.f, p) for p in pts]

    def point(self, mu, p0=None):
        """The point with friction mu (and pressure p0), or None."""
        for pt in self.points:
            if abs(pt.mu - mu) < 1e-9 and (p0 is None or abs(pt.p0 - p0) < 1e-9):
                return pt
        return None

    def attr(self, name, default=""):
        v = self.f.attrs.get(name, default)
        return v.decode() if isinstance(v, bytes) else v


def load_runs(folder):
    """{name: Run} for every slim file in folder (strain, stress, pressure)."""
    runs = {}
    for path in sorted(glob.glob(os.path.join(folder, "*.h5"))):
        run = Run(path)
        runs[run.name] = run
    return runs

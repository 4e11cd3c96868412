"""Helpers shared by bench/compare_lammps and bench/scaling (standard library only).

Timing of a child process with its resource usage (wall time, CPU time, peak RSS,
involuntary context switches) and the machine's background load during the run: the CPU
time every process on the machine used meanwhile (/proc/stat), minus the child's own. On a
shared 2-core machine a background load near 1 core means one of our threads shared a core,
which multi-threaded runs feel badly (every OpenMP barrier or MPI exchange waits for the
descheduled thread).
"""
import os
import re
import subprocess
import sys
import threading
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HZ = os.sysconf("SC_CLK_TCK")


def busy_seconds():
    """CPU seconds spent by all processes of the machine since boot (user+nice+system+irq+softirq+steal)."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return (v[0] + v[1] + v[2] + v[5] + v[6] + (v[7] if len(v) > 7 else 0)) / HZ


def background_load(window=0.5):
    """Cores busy with other work over a short window (this process sleeps meanwhile)."""
    b0, t0 = busy_seconds(), time.perf_counter()
    time.sleep(window)
    return max(0.0, (busy_seconds() - b0) / (time.perf_counter() - t0))


def wait_for_quiet(max_wait, threshold=0.25):
    """Waits up to max_wait seconds for the background load to drop below threshold cores."""
    deadline = time.perf_counter() + max(0.0, max_wait)
    load = background_load()
    while load > threshold and time.perf_counter() < deadline:
        load = background_load(1.0)
    return load


# A scalar busy loop, counting its rounds for `seconds`: the probe of cpu_speeds().
_PROBE = """import time
t, n = time.perf_counter(), 0
while time.perf_counter() - t < %g:
    for _ in range(2000):
        n += 1
print(n)
"""


def cpu_speeds(seconds=0.3):
    """{cpu: rounds per second of a scalar busy loop pinned there}, for every CPU this process
    may run on. The vCPUs of a cloud machine are not equal: on the 2-vCPU machines grains runs
    on, one of them at times runs this loop at ~60% of the other's speed (a sibling thread of
    another tenant, presumably), and grains's SIMD kernels slow by up to 40% there."""
    speeds = {}
    for cpu in sorted(os.sched_getaffinity(0)):
        out = subprocess.run(["taskset", "-c", str(cpu), sys.executable, "-c", _PROBE % seconds],
                             capture_output=True, text=True, check=True).stdout
        speeds[cpu] = int(out) / seconds
    return speeds


PIN_HELP = ("CPU of the one-core runs: 'auto' (where a short scalar probe runs fastest just before, "
            "benchlib.cpu_speeds), a CPU number, or 'none' (the scheduler's choice)")


def check_pin(pin, script):
    """Exits with a message unless pin is 'auto', 'none' or a CPU this process may use."""
    if pin not in ("auto", "none") and not (pin.isdigit() and int(pin) in os.sched_getaffinity(0)):
        sys.exit("%s: --pin %s: not 'auto', 'none' or a CPU this process may use (%s)"
                 % (script, pin, sorted(os.sched_getaffinity(0))))


def choose_cpu(pin):
    """(cpu or None, probe speeds or {}) for --pin: see PIN_HELP."""
    if pin == "auto":
        speeds = cpu_speeds()
        return max(speeds, key=speeds.get), speeds
    return (None if pin == "none" else int(pin)), {}


def describe_pin(cpu, speeds):
    """'CPU 1 (probe CPU 0 0.62, CPU 1 1.00)': the probe's speeds relative to the fastest."""
    if cpu is None:
        return "the scheduler's choice"
    top = max(speeds.values()) if speeds else 1.0
    probe = ", ".join("CPU %d %.2f" % (k, v / top) for k, v in speeds.items())
    return "CPU %d%s" % (cpu, " (probe %s)" % probe if probe else "")


def pinned(cmd, cpu):
    """cmd run on that CPU alone (taskset), or as it is for cpu None."""
    return cmd if cpu is None else ["taskset", "-c", str(cpu)] + list(cmd)


class Run:
    def __init__(self, wall, usage, busy):
        self.wall = wall
        self.cpu = usage.ru_utime + usage.ru_stime
        self.maxrss = usage.ru_maxrss * 1024  # bytes (Linux reports KiB)
        self.nivcsw = usage.ru_nivcsw
        self.background = max(0.0, (busy - self.cpu) / wall) if wall > 0 else 0.0


def run_timed(cmd, cwd=None, env=None, stdout=None, stderr=None, timeout=None):
    """Runs cmd to completion; raises on a non-zero exit, or kills it (SIGKILL, its pid only)
    and raises TimeoutError after `timeout` seconds. Usage covers waited-for descendants."""
    b0 = busy_seconds()
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=stdout, stderr=stderr)
    killed = threading.Event()

    def kill():  # SIGTERM first (mpirun passes it on to its ranks), SIGKILL 5 s later
        killed.set()
        proc.terminate()
        threading.Timer(5.0, lambda: proc.poll() is None and proc.kill()).start()

    timer = threading.Timer(timeout, kill) if timeout else None
    if timer:
        timer.start()
    _, status, usage = os.wait4(proc.pid, 0)
    if timer:
        timer.cancel()
    if killed.is_set():
        raise TimeoutError("killed after %.0f s: %s" % (timeout, " ".join(cmd)))
    wall = time.perf_counter() - t0
    busy = busy_seconds() - b0
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        raise RuntimeError("command failed (%d): %s" % (code, " ".join(cmd)))
    return Run(wall, usage, busy)


def shell(cmd):
    try:
        return subprocess.run(cmd, shell=True, capture_output=True, text=True, cwd=REPO).stdout.strip()
    except OSError:
        return ""


def machine_info():
    model = shell("lscpu | sed -n 's/^Model name:[ \\t]*//p' | head -1") or "unknown"
    cpus = shell("nproc") or "?"
    flags = shell("lscpu | sed -n 's/^Flags://p'")
    simd = "AVX-512" if "avx512f" in flags else ("AVX2" if "avx2" in flags else "SSE")
    mem = shell("free -g | awk '/^Mem:/{print $2}'")
    return "%s, %s cores, %s, %s GiB RAM" % (model, cpus, simd, mem or "?")


def load_average():
    """The 1, 5 and 15 minute load averages (/proc/loadavg) as a string."""
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:3])
    except OSError:
        return "?"


def git_describe():
    """The commit, "-dirty" when tracked files other than the reports differ from it: the
    reports under results/ are rewritten by the very runs that stamp them."""
    commit = shell("git rev-parse --short=12 HEAD") or "unknown"
    changed = shell("git status --porcelain --untracked-files=no -- . ':(exclude)results'")
    return commit + ("-dirty" if changed else "")


def build_line(log_path, default):
    """The compiler, flags and SIMD that `grains run` printed on its "build:" line to the log
    at log_path, or `default` when there is none."""
    with open(log_path) as f:
        m = re.search(r"build: (.*)", f.read())
    return m.group(1).strip() if m else default


def find_grains(explicit=""):
    if explicit:
        return explicit
    for sub in ("build/bench/grains", "build/release/grains", "build/grains"):
        p = os.path.join(REPO, sub)
        if os.access(p, os.X_OK):
            return p
    raise SystemExit("no grains binary under build/ (build it, or pass --grains)")



def relax_scene_toml(n, steps, seed, generator):
    """The relax scene of bench/scaling, bench/ensemble and bench/vcpu_sharing: a random
    bidisperse placement of n disks at packing fraction 0.85, relaxed at fixed box for
    `steps` steps with friction (LAMMPS's conventions), rotation and global drag."""
    return f"""# Generated by bench/{generator}.
[system]
n = {n}
packing_fraction = 0.85
seed = {seed}
inertia_factor = 0.5

[contact]
mu = 0.4
coulomb = "lammps"
history = "projected"

[drag]
rate = 0.5

[run]
dt = 0.05
skin = 0.3
kernel = "simd"

[[protocol]]
kind = "relax"
steps = {steps}
record_every = {steps}
"""


def tile_lammps_data(src, k, dst):
    """Writes the k x k periodic tiling of a square LAMMPS data file (Atoms # sphere, then
    Velocities) to dst: N k^2 disks in a box k times as wide, velocities copied, ids offset
    per tile, image flags 0. A packing tiled this way is the same packing at every N."""
    with open(src) as f:
        lines = f.read().splitlines()
    n = int(next(l for l in lines if l.endswith(" atoms")).split()[0])
    xlo, xhi = map(float, next(l for l in lines if l.endswith("xlo xhi")).split()[:2])
    ylo, yhi = map(float, next(l for l in lines if l.endswith("ylo yhi")).split()[:2])
    lx, ly = xhi - xlo, yhi - ylo
    atoms_at = next(i for i, l in enumerate(lines) if l.startswith("Atoms"))
    vel_at = next(i for i, l in enumerate(lines) if l.startswith("Velocities"))
    atoms = [l.split() for l in lines[atoms_at + 1:] if l.strip()][:n]
    vels = [l.split() for l in lines[vel_at + 1:] if l.strip()][:n]
    # Written line by line: a list of the N k^2 lines would grow this process to ~1 GB at
    # 1.6 M disks, and the peak RSS that wait4 reports for a child forked from it includes
    # the parent's pages it held before exec.
    with open(dst, "w") as f:
        def tiles(rows, line):  # rows written once per tile, ids offset by the tile
            for a in range(k):
                for b in range(k):
                    for t in rows:
                        f.write(line(t, (a * k + b) * n, a, b))

        f.write("LAMMPS data file: %d x %d tiling of %s\n\n" % (k, k, os.path.basename(src)))
        f.write("%d atoms\n2 atom types\n\n" % (n * k * k))
        f.write("%r %r xlo xhi\n%r %r ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n"
                % (xlo, xlo + k * lx, ylo, ylo + k * ly))
        tiles(atoms, lambda t, off, a, b: "%d %s %s %s %r %r %s 0 0 0\n" % (
            int(t[0]) + off, t[1], t[2], t[3], float(t[4]) + a * lx, float(t[5]) + b * ly, t[6]))
        f.write("\nVelocities\n\n")
        tiles(vels, lambda t, off, a, b: "%d %s\n" % (int(t[0]) + off, " ".join(t[1:])))


# The vCPU probes of bench/vcpu_sharing and bench/thread_phases.

def find_probe(explicit, grains):
    candidates = [explicit] if explicit else [
        os.path.join(os.path.dirname(grains), "bench", "grains_vcpu_probe")]
    for p in candidates:
        if os.access(p, os.X_OK):
            return p
    raise SystemExit("no grains_vcpu_probe at %s (build the bench tree, or pass --probe)"
                     % candidates[0])


def probe_on(cpus, probe, args):
    """Starts the probe on every CPU of `cpus` at once; their rates, in that order."""
    procs = [subprocess.Popen(["taskset", "-c", str(c), probe] + args, stdout=subprocess.PIPE,
                              text=True) for c in cpus]
    rates = []
    for p in procs:
        out, _ = p.communicate()
        if p.returncode != 0:
            raise RuntimeError("grains_vcpu_probe %s failed (%d)" % (" ".join(args), p.returncode))
        rates.append(float(out))
    return rates


def probe_values(cpus, probe, args):
    """Runs the probe once, allowed on every CPU of `cpus`; the numbers it prints."""
    out = subprocess.run(["taskset", "-c", ",".join(str(c) for c in cpus), probe] + args,
                         stdout=subprocess.PIPE, text=True)
    if out.returncode != 0:
        raise RuntimeError("grains_vcpu_probe %s failed (%d)" % (" ".join(args), out.returncode))
    return [float(v) for v in out.stdout.split()]


def step_cost(cpus, grains, scenes, n, steps, workdir):
    """(ns per particle-step with a thread per CPU of `cpus`, the build line grains printed)."""
    times, build = {}, "?"
    where = ",".join(str(c) for c in cpus)
    for s in (1, 1 + steps):
        out = os.path.join(workdir, "out_%s.h5" % where)
        log = os.path.join(workdir, "log_%s.txt" % where)
        cmd = ["taskset", "-c", where, grains, "run", scenes[s], "--threads", str(len(cpus)),
               "--out", out, "--force", "--no-progress"]
        with open(log, "w") as err:
            times[s] = run_timed(cmd, stdout=subprocess.DEVNULL, stderr=err).wall
        build = build_line(log, build)
    return (times[1 + steps] - times[1]) / (n * steps) * 1e9, build

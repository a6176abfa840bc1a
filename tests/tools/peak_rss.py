"""Peak RSS of volbake command lines, for the bake/peak_memory tests (issue 13).

peak(vb, *args): the smaller of two runs' peaks in MB, each its own fresh process tree (the
.vdb read helper included): ru_maxrss of a process's children is a running maximum, so a
fresh Python process starts each run.  RSS does not follow the machine's load.
own_peak(vb, *args): the same of volbake's own process, without its children (the .vdb read
helper can be a tree's peak and hide every later stage).
The brick layout below is vb_brick's (src/core/vb_internal.h)."""
import json
import os
import subprocess
import sys
import time

MB = 1024.0 * 1024.0
BRICK_BYTES = 12 + 512 * (4 + 4 + 4) + 64 + 8  # origin, u, v, zone, active bits, normal pointer


def peak(vb, *args):
    runs = []
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c",
            "import resource, subprocess, sys\n"
            "subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL)\n"
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n"] + list(vb) + list(args),
            check=True, capture_output=True, text=True).stdout
        runs.append(int(out.split()[-1]) / 1024.0)
    return min(runs)


def own_peak(vb, *args):
    """(MB, stdout of the last run): VmHWM of the process, read every 10 ms while it lives.  The
    high-water mark only grows, so the last reading misses only a peak of the run's last 10 ms
    (the bake's is at the kernel, a second or more before its end)."""
    runs = []
    for _ in range(2):
        p = subprocess.Popen(list(vb) + list(args), stdout=subprocess.PIPE, text=True)
        hwm = 0
        while p.poll() is None:
            try:
                with open("/proc/%d/status" % p.pid) as f:
                    hwm = max([hwm] + [int(l.split()[1]) for l in f if l.startswith("VmHWM:")])
            except OSError:  # gone between poll and open
                pass
            time.sleep(0.01)
        out = p.stdout.read()
        assert p.wait() == 0 and hwm > 0, (args, p.returncode)
        runs.append(hwm / 1024.0)
    return min(runs), out


class Grid:
    """a grid's sizes in MB from the uv grid's leaf count (`volbake info --json`)"""

    def __init__(self, info_json):
        grids = json.load(open(info_json))["vdb"]["grids"]
        self.leaves = [g["leaf_count"] for g in grids if g["name"] == "uv"][0]
        self.bricks = self.leaves * BRICK_BYTES / MB

    def per_slot(self, nbytes):
        """nbytes a brick slot (512 a brick), in MB"""
        return self.leaves * 512 * nbytes / MB


def for_test(info_json="info.json"):
    """(peak, own_peak, grid) of a bake/peak_memory test (tests/cli/run.sh exports $VB): the two
    measures of $VB's command lines and the sizes of the grid info_json describes"""
    vb = os.environ["VB"].split()
    return (lambda *args: peak(vb, *args)), (lambda *args: own_peak(vb, *args)), Grid(info_json)


def torus_bakes(peak_of, out_ext, *args):
    """(full, base): peaks of the bake of peak_torus_pair.sh's t (TORUS_RES) and b (16^3)"""
    common = ("-q", "-j", "2", "--force") + args
    base = peak_of("bake", "b.gltf", "b.vdb", "-o", "b.out." + out_ext, *common)
    full = peak_of("bake", "t.gltf", "t.vdb", "-o", "t.out." + out_ext, *common)
    return full, base


def within(full, base, bound, detail="", what="peak"):
    """prints the growth of full over base against bound (and what the bound is made of);
    True when it holds"""
    print("%s %.1f MB, baseline %.1f MB: growth %.1f MB, bound %.1f MB%s"
          % (what, full, base, full - base, bound, " (%s)" % detail if detail else ""))
    return full - base <= bound

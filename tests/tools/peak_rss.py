"""Peak RSS of a volbake command line, for the bake/peak_memory tests (issue 13).

peak(vb, *args): the smaller of two runs' peaks in MB, each its own fresh process tree (the
.vdb read helper included): ru_maxrss of a process's children is a running maximum, so a
fresh Python process starts each run.  RSS does not follow the machine's load.
The brick layout below is vb_brick's (src/core/vb_internal.h)."""
import json
import subprocess
import sys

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


def uv_leaves(info_json):
    """the leaf count of the uv grid in a `volbake info --json` report"""
    grids = json.load(open(info_json))["vdb"]["grids"]
    return [g["leaf_count"] for g in grids if g["name"] == "uv"][0]


def for_volbake(vb_command, info_json):
    """(peak, leaves): peak(*args) of the command line vb_command (a string: $VB) and the uv
    grid's leaf count from info_json"""
    vb = vb_command.split()
    return (lambda *args: peak(vb, *args)), uv_leaves(info_json)

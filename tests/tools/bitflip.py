#!/usr/bin/python3
# This file is part of volbake; see src/vb.h for version/license details
"""Random bit flips of one file, one flip a copy, each given to a volbake command.

usage: bitflip.py VOLBAKE FILE [--count N] [--seed S] [--keep DIR] [--cmd "info {}"]
                  [--allow 0,3,4] [--timeout SECONDS]

Copy i of FILE gets one bit flipped (offset and bit from random.Random(S)); `{}` in the
command is replaced by the copy's path (named like FILE, so the extension dispatch is
the same).  Prints a count per outcome ("exit N" or "signal N", "timeout") and, with
--keep, keeps the copies whose outcome is not in --allow as DIR/flip_<offset>_<bit><ext>.
Exit status: 1 when any outcome is outside --allow (exit codes; never a signal), else 0.
"""
import argparse
import collections
import os
import random
import shlex
import shutil
import subprocess
import sys
import tempfile


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("volbake")
    ap.add_argument("file")
    ap.add_argument("--count", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--keep")
    ap.add_argument("--cmd", default="info {}")
    ap.add_argument("--allow", default="0,3,4")
    ap.add_argument("--timeout", type=float, default=60.0)
    a = ap.parse_args()
    allow = {int(x) for x in a.allow.split(",") if x}
    data = open(a.file, "rb").read()
    rng = random.Random(a.seed)
    ext = os.path.splitext(a.file)[1]
    outcomes = collections.Counter()
    bad = 0
    tmp = tempfile.mkdtemp(prefix="volbake-bitflip.")
    try:
        path = os.path.join(tmp, "in" + ext)
        for _ in range(a.count):
            off = rng.randrange(len(data))
            bit = rng.randrange(8)
            b = bytearray(data)
            b[off] ^= 1 << bit
            with open(path, "wb") as f:
                f.write(b)
            argv = [a.volbake] + [path if w == "{}" else w for w in shlex.split(a.cmd)]
            try:
                p = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=a.timeout)
                rc = p.returncode
                what = "signal %d" % -rc if rc < 0 else "exit %d" % rc
                ok = rc >= 0 and rc in allow
            except subprocess.TimeoutExpired:
                what, ok = "timeout", False
            outcomes[what] += 1
            if not ok:
                bad += 1
                print("%s: flip byte %d bit %d" % (what, off, bit), flush=True)
                if a.keep:
                    os.makedirs(a.keep, exist_ok=True)
                    shutil.copy(path, os.path.join(a.keep, "flip_%d_%d%s" % (off, bit, ext)))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("%d flips of %s (seed %d): %s" % (a.count, os.path.basename(a.file), a.seed,
                                            ", ".join("%s: %d" % kv for kv in sorted(outcomes.items()))))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())

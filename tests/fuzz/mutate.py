#!/usr/bin/python3
# The mutation round of issue 10: N random mutations of each kind of input volbake reads,
# each run through the commands that read it, as a user would (the real binary, files on
# disk, a time limit). Passes when every run ends in an allowed exit code (0, 1 for a
# comparison, 3 invalid input, 4 I/O, 5 a resource limit; 2 for a manifest, whose lines are
# command lines) and none in a signal or a hang, and no temporary is left next to an output.
# Each mutation runs one of its kind's commands, in turn.
#   mutate.py VOLBAKE WORKDIR [--count N] [--seed S] [--kinds gltf,glb,obj,vdb,ktx2,raw,manifest]
# Prints one line per kind (runs and exit codes met) and a closing "N passed, N failed".
import argparse, collections, multiprocessing, os, random, shutil, struct, subprocess, sys

ALLOWED = {0, 1, 3, 4, 5}
TIMEOUT = 30


def run(vb, args, cwd):
    """Exit code of one volbake run; -SIG for a signal, 'hang' past the time limit."""
    try:
        p = subprocess.run([vb] + args, cwd=cwd, stdin=subprocess.DEVNULL,
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        return 'hang', b''
    return p.returncode, p.stderr[-300:]


# ---- mutations: bytes, and tokens a random flip rarely builds (numbers, nesting)
EXTREMES = [b'0', b'-1', b'-4', b'1e30', b'-1e30', b'4611686018427387904', b'2147483647',
            b'4294967296', b'nan', b'inf', b'1e-30', b'65536', b'3', b'[[[[[[[[[[[[', b'""']


def mutate(data, rng):
    b = bytearray(data)
    how = rng.randrange(7)
    if how == 0 or len(b) < 8:                      # bit flips
        for _ in range(rng.randint(1, 4)):
            if b:
                i = rng.randrange(len(b)); b[i] ^= 1 << rng.randrange(8)
    elif how == 1:                                  # random bytes overwritten
        i = rng.randrange(len(b))
        for j in range(i, min(len(b), i + rng.randint(1, 8))):
            b[j] = rng.randrange(256)
    elif how == 2:                                  # truncation
        del b[rng.randrange(len(b)):]
    elif how == 3:                                  # a slice duplicated
        i = rng.randrange(len(b)); j = min(len(b), i + rng.randint(1, 64))
        b[i:i] = b[i:j]
    elif how == 4:                                  # a 32-bit field set to an extreme
        i = rng.randrange(max(1, len(b) - 4)) & ~3
        b[i:i + 4] = struct.pack('<I', rng.choice([0, 1, 0x7fffffff, 0xffffffff, 0x80000000,
                                                   rng.randrange(1 << 32)]))
    else:                                           # a number token set to an extreme
        digits = [i for i in range(len(b)) if 48 <= b[i] <= 57 and (i == 0 or not 48 <= b[i - 1] <= 57)]
        if digits:
            i = rng.choice(digits); j = i
            while j < len(b) and (48 <= b[j] <= 57 or b[j] in b'.eE-+'):
                j += 1
            b[i:j] = rng.choice(EXTREMES)
        else:
            b[rng.randrange(len(b))] ^= 0x20
    return bytes(b)


def make_seeds(vb, seeds):
    """Small valid inputs of every kind, made by volbake itself."""
    os.makedirs(seeds, exist_ok=True)
    def ok(args):
        r, err = run(vb, args, seeds)
        if r != 0:
            sys.exit('mutate: seed step failed: volbake %s: %r %s' % (' '.join(args), r, err))
    ok(['synth', 'torus', '--resolution', '12', '-o', 'torus'])
    ok(['synth', 'blob', '--resolution', '12', '--obj', '-o', 'blob'])
    ok(['bake', 'torus.gltf', 'torus.vdb', '-o', 't.ktx2', '-q'])
    ok(['bake', 'torus.gltf', 'torus.vdb', '-o', 't16.ktx2', '-f', 'rgba16f', '--zstd', '-q'])
    ok(['bake', 'torus.gltf', 'torus.vdb', '-o', 't.raw', '-q'])
    ok(['bake', 'torus.gltf', 'torus.vdb', '-o', 'tv.vdb', '-q'])
    # a .glb: the .gltf's JSON with the buffer embedded as the BIN chunk
    import json
    g = json.load(open(os.path.join(seeds, 'torus.gltf')))
    binpath = os.path.join(seeds, g['buffers'][0]['uri'])
    binary = open(binpath, 'rb').read()
    del g['buffers'][0]['uri']
    js = json.dumps(g, separators=(',', ':')).encode()
    js += b' ' * (-len(js) % 4); binary += b'\0' * (-len(binary) % 4)
    glb = struct.pack('<III', 0x46546C67, 2, 12 + 8 + len(js) + 8 + len(binary))
    glb += struct.pack('<II', len(js), 0x4E4F534A) + js + struct.pack('<II', len(binary), 0x004E4942) + binary
    open(os.path.join(seeds, 'torus.glb'), 'wb').write(glb)
    with open(os.path.join(seeds, 'm.txt'), 'w') as f:
        f.write('# a manifest\ntorus.gltf torus.vdb -o out1.ktx2\n')
        f.write('{"mesh": "torus.gltf", "grid": "torus.vdb", "output": "out2.raw", "options": "-f rgba16f"}\n')
        f.write('--no-mesh torus.vdb -o out3.vdb\n')


# kind: (files copied into a run folder, the file mutated, the commands run on it)
KINDS = {
    'gltf': (['torus.gltf', 'torus.bin', 'torus.vdb'], 'torus.gltf',
             [['info', 'torus.gltf'], ['bake', 'torus.gltf', 'torus.vdb', '-o', 'o.ktx2', '-q'],
              ['encode', 'torus.gltf', '-o', 'g.vdb', '--resolution', '16', '-q']]),
    'glb': (['torus.glb', 'torus.vdb'], 'torus.glb',
            [['info', 'torus.glb'], ['bake', 'torus.glb', 'torus.vdb', '-o', 'o.ktx2', '-q'],
             ['encode', 'torus.glb', '-o', 'g.vdb', '--resolution', '16', '-q']]),
    'obj': (['blob.obj', 'torus.vdb'], 'blob.obj',
            [['info', 'blob.obj'], ['encode', 'blob.obj', '-o', 'g.vdb', '--resolution', '16', '-q'],
             ['bake', 'blob.obj', 'torus.vdb', '-o', 'o.ktx2', '-q']]),
    'vdb': (['torus.gltf', 'torus.bin', 'torus.vdb'], 'torus.vdb',
            [['info', 'torus.vdb'], ['bake', 'torus.gltf', 'torus.vdb', '-o', 'o.ktx2', '-q'],
             ['bake', '--no-mesh', 'torus.vdb', '-o', 'o.vdb', '-q']]),
    'tvdb': (['tv.vdb', 't.ktx2'], 'tv.vdb', [['info', 'tv.vdb'], ['diff', 'tv.vdb', 't.ktx2']]),
    'ktx2': (['t.ktx2', 't16.ktx2'], 't.ktx2', [['info', 't.ktx2'], ['diff', 't.ktx2', 't16.ktx2']]),
    'ktx2z': (['t.ktx2', 't16.ktx2'], 't16.ktx2', [['info', 't16.ktx2'], ['diff', 't.ktx2', 't16.ktx2']]),
    'raw': (['t.raw', 't.json', 't.ktx2'], 't.raw', [['info', 't.raw'], ['diff', 't.raw', 't.ktx2']]),
    'rawjson': (['t.raw', 't.json', 't.ktx2'], 't.json', [['info', 't.raw'], ['diff', 't.raw', 't.ktx2']]),
    # an image (issue 12): libpng, or OpenImageIO once the signature is hit
    'png': (['torus_normal.png'], 'torus_normal.png', [['info', 'torus_normal.png']]),
    'manifest': (['torus.gltf', 'torus.bin', 'torus.vdb', 'm.txt'], 'm.txt',
                 [['bake', '--batch', 'm.txt', '-q']]),
}


def one_case(case):
    """One mutation, run through one of its kind's commands (they take turns): the exit
    code met, and a failure line or None."""
    vb, workdir, seeds, kind, n, data = case
    files, target, commands = KINDS[kind]
    cmd = commands[n % len(commands)]
    d = os.path.join(workdir, 'run-%s-%d' % (kind, n))
    os.makedirs(d)
    for f in files:
        shutil.copy(os.path.join(seeds, f), d)
    open(os.path.join(d, target), 'wb').write(data)
    rc, err = run(vb, cmd, d)
    left = [f for f in os.listdir(d) if f.startswith('.')]
    allowed = ALLOWED | ({2} if kind == 'manifest' else set())  # a manifest line is a command line
    line = None
    if rc not in allowed or left:
        keep = os.path.join(workdir, 'failed', '%s-%d%s' % (kind, n, os.path.splitext(target)[1]))
        os.makedirs(os.path.dirname(keep), exist_ok=True)
        open(keep, 'wb').write(data)
        line = '%s: volbake %s -> %r%s %s' % (keep, ' '.join(cmd), rc, ' (left %s)' % left if left else '',
                                              err.decode('utf-8', 'replace').strip()[-200:])
    shutil.rmtree(d, ignore_errors=True)
    return rc, line


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('volbake'); ap.add_argument('workdir')
    ap.add_argument('--count', type=int, default=1000)
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--kinds', default=','.join(KINDS))
    ap.add_argument('--jobs', type=int, default=2)
    a = ap.parse_args()
    vb = os.path.abspath(a.volbake)
    shutil.rmtree(a.workdir, ignore_errors=True)
    seeds = os.path.join(a.workdir, 'seeds'); make_seeds(vb, seeds)
    passed = failed = 0
    pool = multiprocessing.Pool(a.jobs)
    for kind in a.kinds.split(','):
        rng = random.Random('%d:%s' % (a.seed, kind))
        original = open(os.path.join(seeds, KINDS[kind][1]), 'rb').read()
        cases = [(vb, a.workdir, seeds, kind, n, mutate(original, rng)) for n in range(a.count)]
        codes = collections.Counter(); bad = []
        for rc, line in pool.imap(one_case, cases, chunksize=8):
            codes[rc] += 1
            if line:
                bad.append(line)
        print('%-8s %5d mutations, exit codes: %s' % (kind, a.count,
              ', '.join('%s×%d' % (k, v) for k, v in sorted(codes.items(), key=lambda kv: str(kv[0])))))
        for line in bad[:10]:
            print('  FAIL ' + line)
        failed += len(bad); passed += a.count - len(bad)
    print('mutate: %d passed, %d failed' % (passed, failed))
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())

# issue 10 item 6: every signal whose default action ends the process (SIGHUP, SIGQUIT,
# SIGALRM, SIGUSR1, SIGUSR2, SIGPIPE, SIGXFSZ, SIGXCPU; SIGINT and SIGTERM are in
# errors/sigterm.sh) removes the temporaries and the process dies of it.  Stopped by gdb at
# the commit, when the temporaries exist (a .raw output: two of them; a batch: two jobs).
set -e
$VB synth torus --resolution 16 -q -o t
printf 't.gltf t.vdb -o out/a.raw\nt.gltf t.vdb -o out/b.ktx2\n' > jobs.txt
mkdir out
for sig in SIGHUP SIGQUIT SIGALRM SIGUSR1 SIGUSR2 SIGPIPE SIGXFSZ SIGXCPU; do
  for args in "bake t.gltf t.vdb -o out/t.raw" "bake --batch jobs.txt -j2"; do
    [ "$args" = "bake t.gltf t.vdb -o out/t.raw" ] || [ $sig = SIGHUP ] || continue
    gdb -q -batch -nx -ex 'set auto-solib-add off' -ex 'set debuginfod enabled off' -ex "handle $sig nostop noprint pass" -ex 'break vb_output_commit' -ex run \
        -ex 'shell ls -A out > during.txt' -ex delete -ex "signal $sig" --args $VOLBAKE $args > gdb.txt 2>&1 || true
    grep -q "Program terminated with signal $sig" gdb.txt || { echo "$sig $args:"; cat gdb.txt; exit 1; }
    grep -q '^\.' during.txt || { echo "$sig $args: no temporary seen"; cat during.txt; exit 1; }
    [ -z "$(ls -A out)" ] || { echo "$sig $args: left"; ls -A out; exit 1; }
  done
done
# a signal the parent ignores stays ignored (nohup): the bake finishes
$PY -c "
import signal, subprocess, sys
signal.signal(signal.SIGHUP, signal.SIG_IGN)
p = subprocess.Popen(['$VOLBAKE', 'bake', 't.gltf', 't.vdb', '-o', 'out/n.ktx2', '-q'])
p.send_signal(signal.SIGHUP)
sys.exit(p.wait())"
[ -s out/n.ktx2 ]

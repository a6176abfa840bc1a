# A .raw + .json pair whose .json declares a huge texture (issue 10 item 11): the declared
# size is checked against the memory budget before the .raw is read (here a sparse 4 GiB
# file), exit 5 naming the file.
set -e
$VB synth torus --resolution 16 -q -o t
$VB bake t.gltf t.vdb -o t.raw -q
$PY - <<'PY'
import json
j = json.load(open("t.json"))
fmt = j["format"] if "format" in j else None
def dims(x):
    if isinstance(x, dict):
        for k, v in x.items():
            if k == "dims" and isinstance(v, list) and len(v) == 3:
                x[k] = [1024, 1024, 1024]
            else:
                dims(v)
dims(j)
json.dump(j, open("big.json", "w"))
PY
grep -q "1024, 1024, 1024" big.json
truncate -s 4G big.raw
set +e
timeout 20 $VB info big.raw --max-memory 1G > out.txt 2> err.txt; rc=$?
set -e
rm -f big.raw
[ "$rc" = 5 ] || { echo "exit $rc"; cat err.txt; exit 1; }
grep -q "big.raw: needs 4.0 GiB of texture memory, over the 1.0 GiB limit (--max-memory)" err.txt

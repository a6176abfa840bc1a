# A glTF's images are never read, yet no output may replace them: eval's --heatmap and a
# bake's --depfile named like the normal map (images[0].uri) are refused (exit 2, naming
# the image) and the image stays as it was; so is encode's grid named like a glTF buffer.
set -e
$VB synth torus --resolution 16 -q -o t
cp t_normal.png keep.png
$VB bake t.gltf t.vdb -o t.ktx2 -q
rc=0; $VB eval t.gltf t.vdb t.ktx2 --heatmap t_normal.png 2> e1.txt || rc=$?
[ $rc = 2 ] && grep -q 't_normal.png: the heatmap would overwrite an input (.*t_normal.png)' e1.txt || { cat e1.txt; exit 11; }
rc=0; $VB bake t.gltf t.vdb -o t2.ktx2 --depfile t_normal.png 2> e2.txt || rc=$?
[ $rc = 2 ] && grep -q 't_normal.png: the depfile would overwrite an input (.*t_normal.png)' e2.txt || { cat e2.txt; exit 12; }
cmp t_normal.png keep.png; [ ! -e t2.ktx2 ]
# the same image named through a percent-encoded uri in a subfolder, hit by -o's spelling
mkdir -p tex; cp keep.png tex/n.png
$PY - <<'PY'
import json
g = json.load(open("t.gltf"))
g["images"] = [{"uri": "tex/%6E.png"}]
json.dump(g, open("u.gltf", "w"))
PY
rc=0; $VB eval u.gltf t.vdb t.ktx2 --heatmap ./tex/../tex/n.png 2> e3.txt || rc=$?
[ $rc = 2 ] && grep -q 'the heatmap would overwrite an input (.*tex/n.png)' e3.txt || { cat e3.txt; exit 13; }
cmp tex/n.png keep.png
# encode's grid named like a glTF buffer of its mesh (not only like the mesh itself)
$PY - <<'PY'
import json
g = json.load(open("t.gltf"))
g["buffers"][0]["uri"] = "g.vdb"
json.dump(g, open("e.gltf", "w"))
PY
cp t.bin g.vdb
rc=0; $VB encode e.gltf -o g.vdb --resolution 16 2> e4.txt || rc=$?
[ $rc = 2 ] && grep -q 'g.vdb: the output would overwrite an input (.*g.vdb)' e4.txt || { cat e4.txt; exit 14; }
cmp g.vdb t.bin
# synth's prefix naming a folder would write hidden files (d/.gltf, d/.vdb)
mkdir d
rc=0; $VB synth torus --resolution 16 -o d/ 2> e5.txt || rc=$?
[ $rc = 2 ] && grep -q 'd/: the output prefix names a folder' e5.txt || { cat e5.txt; exit 15; }
[ -z "$(ls -A d)" ]

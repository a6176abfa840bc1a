# issue 10 item 3: -o naming a file the mesh references is refused before anything is
# written: a glTF buffer named like an output (t.raw), a buffer that is a .raw output's
# .json sidecar (o.json), and an OBJ's .mtl as the depfile.  Inputs unchanged.
set -e
$VB synth torus --resolution 16 -q -o t
$PY - <<'PY'
import json
g = json.load(open("t.gltf"))
g["buffers"][0]["uri"] = "t.raw"; json.dump(g, open("a.gltf", "w"))
g["buffers"][0]["uri"] = "o.json"; json.dump(g, open("b.gltf", "w"))
PY
cp t.bin t.raw; cp t.bin o.json; cp t.bin keep.bin
rc=0; $VB bake a.gltf t.vdb -o t.raw 2> e1.txt || rc=$?
[ $rc = 2 ] && grep -q 't.raw: the output would overwrite an input' e1.txt || { cat e1.txt; exit 11; }
rc=0; $VB bake b.gltf t.vdb -o o.raw 2> e2.txt || rc=$?
[ $rc = 2 ] && grep -q "o.json: the output's .json would overwrite an input (.*o.json)" e2.txt || { cat e2.txt; exit 12; }
cmp t.raw keep.bin; cmp o.json keep.bin; [ ! -e o.raw ]
# an OBJ (one triangle inside the grid) with its material library
cat > m.obj <<'OBJ'
mtllib m.mtl
v 0.3 0 0
v 0.35 0.05 0
v 0.3 0.05 0.05
vt 0 0
vt 1 0
vt 0 1
usemtl a
f 1/1 2/2 3/3
OBJ
printf 'newmtl a\nKd 1 1 1\n' > m.mtl; cp m.mtl keep.mtl
rc=0; $VB bake m.obj t.vdb -o m.ktx2 --depfile m.mtl 2> e3.txt || rc=$?
[ $rc = 2 ] && grep -q 'm.mtl: the depfile would overwrite an input (.*m.mtl)' e3.txt || { cat e3.txt; exit 13; }
cmp m.mtl keep.mtl; [ ! -e m.ktx2 ]

# A quick round of `make mutate`: random mutations of every input kind (glTF, GLB, OBJ, VEUV
# and tangent .vdb, KTX2 plain and zstd, .raw and its .json, a PNG image, a batch manifest) through the
# commands that read them; any signal, hang, exit code outside 0-5 or temporary left fails.
set -e
"$PY" "$ROOT/tests/fuzz/mutate.py" "$VOLBAKE" work --count 6 --seed 7

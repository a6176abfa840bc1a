echo "this is not a VDB file" > bad.vdb
$VB bake --no-mesh bad.vdb -o out.ktx2
rc=$?; [ -e out.ktx2 ] && exit 9; exit $rc

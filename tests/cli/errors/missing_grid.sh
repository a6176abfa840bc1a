$VB bake --no-mesh nope.vdb -o out.ktx2
rc=$?; [ -e out.ktx2 ] && exit 9; exit $rc

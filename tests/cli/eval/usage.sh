# usage errors exit 2 with one line and the usage: argument count, bad values, a
# heatmap that is not a .png; --help prints the usage on stdout and exits 0
$VB eval a.gltf b.vdb 2> count.err; [ $? = 2 ] || exit 9
grep -q "expected three inputs" count.err || exit 8
grep -q "^usage: volbake eval" count.err || exit 7
$VB eval --ref normals a b c 2>/dev/null; [ $? = 2 ] || exit 6
$VB eval --samples 0 a b c 2>/dev/null; [ $? = 2 ] || exit 5
$VB eval --max-mean -1 a b c 2>/dev/null; [ $? = 2 ] || exit 4
$VB eval --heatmap h.jpg a b c 2>/dev/null; [ $? = 2 ] || exit 3
$VB eval --bogus a b c 2>/dev/null; [ $? = 2 ] || exit 2
$VB eval --help | grep -q "^usage: volbake eval" || exit 1
exit 0

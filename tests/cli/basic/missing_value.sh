# a long option without its value names the option (not a stray character); exit 2
$VB bake --no-mesh g.vdb -o o.ktx2 --pad 2> err.txt
rc=$?; [ "$rc" = 2 ] || exit 9
head -n1 err.txt | grep -qx "volbake bake: error: option '--pad' needs a value" || exit 8
$VB synth torus -o t --resolution 2> err2.txt
[ $? = 2 ] && head -n1 err2.txt | grep -qx "volbake synth: error: option '--resolution' needs a value"

# The README's make and ninja rules work as written: the first build bakes, the second has
# nothing to do, a changed buffer (named only by the depfile) rebakes
set -e
mkdir assets baked
$VB synth torus --resolution 12 --mesh-segments 16 -q -o assets/hero
printf 'baked/%%.ktx2: assets/%%.gltf assets/%%.vdb\n\t$(VOLBAKE) bake $< assets/$*.vdb -o $@ --depfile $@.d -q\n-include $(wildcard baked/*.ktx2.d)\n' > Makefile
make -s baked/hero.ktx2 VOLBAKE="$VB" > m1.txt
[ -s baked/hero.ktx2 ] && grep -q "assets/hero.bin" baked/hero.ktx2.d
make baked/hero.ktx2 VOLBAKE="$VB" | grep -q "is up to date"
rm -rf baked && mkdir baked
printf 'rule vbake\n  command = %s bake $in -o $out --depfile $out.d -q\n  depfile = $out.d\n  deps = gcc\n  restat = 1\nbuild baked/hero.ktx2: vbake assets/hero.gltf assets/hero.vdb\n' "$VB" > build.ninja
ninja > n1.txt
grep -q "1/1" n1.txt
ninja | grep -q "no work to do"
ninja -t deps | grep -q "assets/hero.bin"
cp baked/hero.ktx2 before.ktx2
$VB synth torus --resolution 12 --mesh-segments 16 --skew 0.3 -q -o assets/hero # new .bin bytes
ninja | grep -q "1/1"
! cmp -s before.ktx2 baked/hero.ktx2

# Issue 10 item 9: a buffer URI with %0A (or %09, or ';') plus a file of that name in the
# asset folder used to write new rules into the --depfile, which the README's recipes
# (-include baked/*.ktx2.d) then ran on the next make.  Every path the depfile names is now
# checked first: a byte make or ninja cannot read back as the same name is refused, exit 3
# naming the file and the byte, before any output is written.  Names both read the same way
# (space, '#', ':', '$', UTF-8) still work, checked with real make and ninja.
set -e
mkdir assets baked
$VB synth torus --resolution 12 --mesh-segments 16 -q -o assets/hero
# payloads: buffer files whose names hold a newline and a rule, a ';' and a command, ...
$PY - <<'PY'
import json, shutil, urllib.parse
d = json.load(open('assets/hero.gltf'))
# (no spaces: the old code escaped them; ${IFS} reaches the shell as $$ becomes $; the
# attacker ships x.bin and y.bin too, so that make finds every prerequisite)
for decoy in ['x.bin', 'y.bin']:
    shutil.copy('assets/hero.bin', 'assets/' + decoy)
for tag, name in [('nl', 'x.bin\nall:;touch${IFS}PWNED_NL\nx:'), ('tab', 'x\t.bin'),
                  ('semi', 'y.bin;touch${IFS}PWNED_SEMI'), ('eq', 'SHELL=x.bin'), ('bar', 'a|b.bin')]:
    shutil.copy('assets/hero.bin', 'assets/' + name)
    d['buffers'][0]['uri'] = urllib.parse.quote(name)
    open('assets/%s.gltf' % tag, 'w').write(json.dumps(d))
PY
# the README's make recipe, with an "all" target; make twice (the second reads the depfiles)
printf 'all: baked/nl.ktx2 baked/semi.ktx2 baked/hero.ktx2\nbaked/%%.ktx2: assets/%%.gltf assets/hero.vdb\n\t$(VOLBAKE) bake $< assets/hero.vdb -o $@ --depfile $@.d -q\n-include $(wildcard baked/*.ktx2.d)\n' > Makefile
make -k -s VOLBAKE="$VB" > make1.txt 2>&1 || true
sleep 1; touch assets/nl.gltf assets/semi.gltf
make -k -s VOLBAKE="$VB" > make2.txt 2>&1 || true
[ ! -e PWNED_NL ] || { echo "newline injection ran"; exit 1; }
[ ! -e PWNED_SEMI ] || { echo "';' injection ran"; exit 1; }
[ -s baked/hero.ktx2 ] && grep -q "assets/hero.bin" baked/hero.ktx2.d
[ ! -e baked/nl.ktx2 ] && [ ! -e baked/nl.ktx2.d ] && [ ! -e baked/semi.ktx2.d ]
grep -q "cannot name this file: it holds byte 0x0a" make1.txt
for tag in nl tab semi eq bar; do
  if $VB bake assets/$tag.gltf assets/hero.vdb -o baked/$tag.ktx2 --depfile baked/$tag.ktx2.d 2> err.txt; then
    echo "$tag: exit 0"; exit 1; else rc=$?; fi
  [ "$rc" = 3 ] || { echo "$tag: exit $rc"; cat err.txt; exit 1; }
  grep -q "cannot name this file: it holds" err.txt
  [ ! -e baked/$tag.ktx2 ] && [ ! -e baked/$tag.ktx2.d ]
done
grep -q "assets/a|b.bin: --depfile baked/bar.ktx2.d cannot name this file: it holds '|'" err.txt
# without --depfile the same asset bakes (only the depfile cannot hold the name)
$VB bake assets/nl.gltf assets/hero.vdb -o baked/plain.ktx2 -q
[ -s baked/plain.ktx2 ]
# names make and ninja both read back as they are: space, '#', ':', '$', UTF-8
$PY - <<'PY'
import json, shutil, urllib.parse
d = json.load(open('assets/hero.gltf'))
name = 'odd #1: $HOME é.bin'
shutil.copy('assets/hero.bin', 'assets/' + name)
d['buffers'][0]['uri'] = urllib.parse.quote(name)
open('assets/odd.gltf', 'w').write(json.dumps(d))
PY
make -s baked/odd.ktx2 VOLBAKE="$VB"
grep -qF 'assets/odd\ \#1\:\ $$HOME\ é.bin' baked/odd.ktx2.d
make baked/odd.ktx2 VOLBAKE="$VB" | grep -q "is up to date"
sleep 1; touch "assets/odd #1: \$HOME é.bin"
make -n baked/odd.ktx2 VOLBAKE="$VB" | grep -q "bake assets/odd.gltf"
# ninja: the same depfile (deps = gcc); `ninja -t deps` lists the odd name exactly
rm -rf baked && mkdir baked
printf 'rule vbake\n  command = %s bake $in -o $out --depfile $out.d -q\n  depfile = $out.d\n  deps = gcc\nbuild baked/odd.ktx2: vbake assets/odd.gltf assets/hero.vdb\nbuild baked/semi.ktx2: vbake assets/semi.gltf assets/hero.vdb\n' "$VB" > build.ninja
ninja baked/odd.ktx2 > /dev/null
ninja -t deps baked/odd.ktx2 | grep -qxF '    assets/odd #1: $HOME é.bin'
if ninja baked/semi.ktx2 > n.txt 2>&1; then exit 1; fi
[ ! -e PWNED_SEMI ] && grep -q "cannot name this file" n.txt

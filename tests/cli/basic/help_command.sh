# `volbake help bake` is `volbake bake --help`, on stdout, exit 0
set -e
$VB help bake > a.txt
$VB bake --help > b.txt
cmp a.txt b.txt
$VB help synth | grep -q -- '--resolution'
grep -q -- '--seam-order' a.txt

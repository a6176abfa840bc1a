# `help bake` and the man page's -f say that rgba16f/rgba32f carry heights in w for the
# shader's VOLBAKE_HEIGHTS, and name the key that says which code a texture holds
set -e
$VB help bake > h.txt
sed -n '/^  -f, --format/,/^  -[a-z-]\|^      --/p' h.txt > f.txt
grep -q 'rgba16f, rgba32f: #define VOLBAKE_HEIGHTS in the shader' f.txt
grep -q 'volbake.wCode' f.txt
if awk 'length > 100' h.txt | grep -q .; then echo "a help line over 100 columns" >&2; exit 1; fi
sed -n '/^\.SH BAKE OPTIONS/,/^\.SH SYNTH OPTIONS/p' "$ROOT/man/volbake.1" |
  sed -n '/^\.BR \\-f/,/^\.TP/p' > man.txt
grep -q 'VOLBAKE_HEIGHTS' man.txt
grep -q 'volbake.wCode' man.txt
echo ok

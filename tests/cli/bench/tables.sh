# bench --tables LIST runs only the tables listed (the kernel alone for issue 13's
# measurements); anything but numbers 1..9 is a usage error (exit 2) naming the value;
# table 9 (the 2048^3 narrow band, opt-in) runs only when listed
set -e
$VB bench --quick --tables 1,4 > out.md 2> err.txt
grep -q "^## 1. Kernel" out.md
grep -q "^## 4. Quantization" out.md
! grep -q "^## [235678]\." out.md
grep -q "texels whose bytes differ from the scalar reference kernel (every grid) | 0 |" out.md
# with -o and no table 3 there is no error data: bench.md and bench.csv, no error.dat (this
# crashed on a NULL error table before)
$VB bench --quick --tables 4 -o res > out.md 2> err.txt
cmp out.md res/bench.md
[ -s res/bench.csv ] && [ ! -e res/error.dat ]
for bad in 0 10 x 1,,2 ""; do
  set +e
  $VB bench --quick --tables "$bad" > /dev/null 2> err.txt; rc=$?
  set -e
  [ "$rc" = 2 ] || { echo "--tables '$bad': exit $rc, expected 2"; cat err.txt; exit 1; }
  grep -q -- "--tables takes numbers 1..9" err.txt
done
# table 9 alone (-o: whole bakes; --quick: the torus at 64): the .vdb bake's rows, none of table 8
$VB bench --quick --tables 9 -o res9 > out9.md 2> err.txt
grep -q "^## 9. Narrow band in a 2048^3 box" out9.md
! grep -q "^## 8\." out9.md
grep -q "^| torus64 | vdb | read | " out9.md
grep -q "^| torus64 | vdb | peak RSS | " out9.md
grep -q "^| torus64 | ktx2 | not baked | " out9.md
! grep -q "^| torus64 | ktx2 | read | " out9.md

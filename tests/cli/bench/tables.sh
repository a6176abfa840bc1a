# bench --tables LIST runs only the tables listed (the kernel alone for issue 13's
# measurements); anything but numbers 1..8 is a usage error (exit 2) naming the value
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
for bad in 0 9 x 1,,2 ""; do
  set +e
  $VB bench --quick --tables "$bad" > /dev/null 2> err.txt; rc=$?
  set -e
  [ "$rc" = 2 ] || { echo "--tables '$bad': exit $rc, expected 2"; cat err.txt; exit 1; }
  grep -q -- "--tables takes numbers 1..8" err.txt
done

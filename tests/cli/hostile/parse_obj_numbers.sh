# Issue 10 item 15: tinyobjloader reads "nan", "inf" or "1x" as 0 without a word, so
# `v nan 0 0` became a vertex at the origin.  Every number of a v, vt or vn line is now
# checked first: exit 3 naming the file, the line and the token.  Ordinary numbers
# (signs, exponents, comments after the numbers) read as before.
set -e
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n' > ok.obj
$VB encode ok.obj -o ok.vdb -q --resolution 8
printf '# comment\nv -0.5e0 +0 0.0 # a comment\nv 1E0 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n' > ok2.obj
$VB bake ok2.obj ok.vdb -o ok2.ktx2 -q
for bad in "v nan 0 0" "v 0 inf 0" "vt 0 NaN" "vn 0 0 1x" "v 0 0 1e999" "v 0 0x10 0"; do
  printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n%s\nf 1/1 2/2 3/3\n' "$bad" > bad.obj
  if $VB bake bad.obj ok.vdb -o bad.ktx2 -q 2> err.txt; then echo "$bad: exit 0"; exit 1; else rc=$?; fi
  [ "$rc" = 3 ] || { echo "$bad: exit $rc"; cat err.txt; exit 1; }
  grep -q "bad.obj: line 7: \".*\" is not a finite number" err.txt || { cat err.txt; exit 1; }
  if $VB info bad.obj -q 2> err.txt; then echo "info $bad: exit 0"; exit 1; fi
  [ ! -e bad.ktx2 ]
done

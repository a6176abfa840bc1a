# every tangent kernel the CPU has (VOLBAKE_TEST_KERNEL) bakes the shipped samples to the
# same bytes as the scalar reference and as the default choice (issue 13: the fast paths are
# bit-identical; on an AVX-512 machine the default never runs avx2 or simd)
set -e
for s in torus48 sphere32_mirror cylinder32_skew; do
  $VB bake "$ROOT/samples/$s.gltf" "$ROOT/samples/$s.vdb" -o $s.best.ktx2 -f rgba32f -j 2
  for k in scalar simd avx2 avx512; do
    if VOLBAKE_TEST_KERNEL=$k $VB bake "$ROOT/samples/$s.gltf" "$ROOT/samples/$s.vdb" -o $s.$k.ktx2 \
        -f rgba32f -j 2 2>err; then
      grep -q "note: tangent kernel $k (VOLBAKE_TEST_KERNEL)" err
      cmp $s.scalar.ktx2 $s.$k.ktx2
      cmp $s.best.ktx2 $s.$k.ktx2
      echo "$s $k: identical"
    else
      # scalar and simd are always built in; a CPU without AVX2 / AVX-512 skips those
      case $k in scalar | simd) cat err; exit 1 ;; esac
      grep -q "VOLBAKE_TEST_KERNEL='$k': not available on this CPU or build" err
      echo "$s $k: not on this CPU"
    fi
  done
done
# a name that is no kernel is a usage error, not the default silently
if VOLBAKE_TEST_KERNEL=avx3 $VB bake "$ROOT/samples/torus48.gltf" "$ROOT/samples/torus48.vdb" -o x.ktx2 2>err; then
  exit 1
else
  [ $? = 2 ] && grep -q "not scalar, simd, avx2 or avx512" err && [ ! -e x.ktx2 ]
fi

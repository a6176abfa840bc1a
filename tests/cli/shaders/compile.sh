# the shipped shaders (shaders/) compile with Debian's glslangValidator (glslang-tools):
# the GLSL as GLSL ES 3.00 (WebGL2) and as Vulkan GLSL 4.50 (to SPIR-V), the HLSL as a
# pixel shader (-D, a small test entry point), the Godot include as GLSL ES after its
# uniform hints are removed (its language is GLSL ES 3.00 with hints); each with every
# packing's #define.  Then a copy with one ';' removed must fail each check, so a
# syntax error cannot pass unnoticed.
set -u
S=${SHADERS:-$ROOT/shaders}
G=glslangValidator
fail=0
check() { # name file command...: the command must succeed
  name=$1; shift
  if ! "$@" >log 2>&1; then echo "FAIL $name"; cat log; fail=1; fi
}
es() { # defines glsl-file -> es.frag
  { printf '#version 300 es\nprecision highp float;\nprecision highp sampler3D;\n%s\n' "$1"; cat "$2"
    printf 'uniform sampler3D uT;\nuniform mat4 uM;\nin vec3 vP;\nin vec3 vN;\nout vec4 o;\n'
    printf 'void main() { o = volbake_tangent(uT, uM, vP, normalize(vN)); }\n'; } > es.frag
}
vk() {
  { printf '#version 450\n%s\n' "$1"; cat "$2"
    printf 'layout(binding = 0) uniform sampler3D uT;\nlayout(binding = 1) uniform U { mat4 uM; };\n'
    printf 'layout(location = 0) in vec3 vP;\nlayout(location = 1) in vec3 vN;\nlayout(location = 0) out vec4 o;\n'
    printf 'void main() { o = volbake_tangent(uT, uM, vP, normalize(vN)); }\n'; } > vk.frag
}
hlsl() {
  { printf '%s\n' "$1"; cat "$2"
    printf 'Texture3D<float4> T : register(t0);\ncbuffer C : register(b0) { float4x4 M; };\n'
    printf 'float4 test_main(float3 p : TEXCOORD0, float3 n : TEXCOORD1) : SV_Target {\n'
    printf '  float4 tw = volbake_tangent(T, M, p, normalize(n));\n'
    printf '  return float4(mul(volbake_tbn(tw, normalize(n)), float3(0, 0, 1)), tw.w);\n}\n'; } > t.hlsl
}
gd() {
  { printf '#version 300 es\nprecision highp float;\nprecision highp sampler3D;\n%s\n' "$1"
    sed 's/^\(uniform [^:]*\) : [^;]*;/\1;/' "$2"
    printf 'in vec3 vP;\nin vec3 vN;\nout vec4 o;\nvoid main() { o = volbake_tangent(vP, normalize(vN)); }\n'; } > gd.frag
}
run_all() { # dir [file]: every file (or only that one), every packing
  for def in "" "#define VOLBAKE_RGB10A2" "#define VOLBAKE_RGBA8U" "#define VOLBAKE_HEIGHTS"; do
    if [ "${2:-glsl}" = glsl ]; then
      es "$def" "$1/volbake_tangent.glsl"; check "glsl es 3.00 $def" $G -S frag es.frag
      vk "$def" "$1/volbake_tangent.glsl"; check "glsl vulkan $def" $G -V -S frag -o vk.spv vk.frag
    fi
    if [ "${2:-hlsl}" = hlsl ]; then
      hlsl "$def" "$1/volbake_tangent.hlsl"; check "hlsl $def" $G -D -V -e test_main -S frag -o hlsl.spv t.hlsl
    fi
    if [ "${2:-gdshaderinc}" = gdshaderinc ]; then
      gd "$def" "$1/volbake_tangent.gdshaderinc"; check "godot $def" $G -S frag gd.frag
    fi
  done
}
for f in volbake_tangent.glsl volbake_tangent.hlsl volbake_tangent.gdshaderinc; do
  [ -f "$S/$f" ] || { echo "missing $S/$f"; exit 1; }
done
run_all "$S"
[ "$fail" = 0 ] || exit 1

# negative control: a missing ';' in each file fails its checks
mkdir broken
for f in volbake_tangent.glsl volbake_tangent.hlsl volbake_tangent.gdshaderinc; do
  cp "$S"/volbake_tangent.* broken/
  sed -i '0,/float len = length(t);/s//float len = length(t)/' "broken/$f"
  cmp -s "$S/$f" "broken/$f" && { echo "the negative control did not change $f"; exit 1; }
  out=$(fail=0; run_all broken "${f#volbake_tangent.}"; echo "fail=$fail")
  case "$out" in *fail=1) ;; *) echo "a syntax error in $f passed the check"; exit 1 ;; esac
done
echo "shaders compile: glsl (es 3.00, vulkan), hlsl, godot; a syntax error fails"

# shaders/volbake_tangent.glsl (the fetch eval's "coherent" rows measure) compiles as a
# GLSL 3.30 fragment shader, for the float packings and for rgb10a2 (glslangValidator from
# glslang-tools; skipped without it)
set -e
command -v glslangValidator >/dev/null || { echo "skip: no glslangValidator"; exit 0; }
src=$ROOT/shaders/volbake_tangent.glsl
for def in "" "#define VOLBAKE_RGB10A2" "#define VOLBAKE_HEIGHTS"; do
    { printf '#version 330\n%s\n' "$def"; cat "$src"
      printf 'uniform sampler3D uT;\nuniform mat4 uM;\nin vec3 vP;\nin vec3 vN;\nout vec4 o;\n'
      printf 'void main() { o = volbake_tangent(uT, uM, vP, normalize(vN)); }\n'; } > t.frag
    glslangValidator t.frag
done

$VB synth torus --resolution 16 -q -o t || exit 9
printf '{"asset":{"version":"2.0"},"extensionsRequired":["KHR_draco_mesh_compression"],"extensionsUsed":["KHR_draco_mesh_compression"]}' > d.gltf
$VB bake d.gltf t.vdb -o out.ktx2
rc=$?; [ -e out.ktx2 ] && exit 8; exit $rc

$VB bake --bogus a.gltf b.vdb -o c.ktx2

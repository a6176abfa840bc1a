$VB bake -f rgb9 --no-mesh b.vdb -o c.ktx2

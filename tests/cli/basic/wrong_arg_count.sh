$VB bake only_one.vdb -o out.ktx2

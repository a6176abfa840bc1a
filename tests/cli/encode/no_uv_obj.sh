# a mesh without texture coordinates cannot be encoded: exit 3, the file and the problem named, no output
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' > plain.obj
$VB encode plain.obj -o g.vdb
rc=$?; [ -e g.vdb ] && exit 8; exit $rc

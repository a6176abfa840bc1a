# a file that does not exist: exit 4
$VB info missing.vdb

# The man page renders with no troff warning: a text line that starts with "." is read as
# a request and its words vanish from the page (".json, the depfile) is compared ..." lost
# half of -o's sentence), an unknown escape or macro shows as garbage.  groff -ww: all
# warnings.
set -e
groff -man -Tutf8 -ww "$ROOT/man/volbake.1" > page.txt 2> warnings.txt
[ ! -s warnings.txt ] || { cat warnings.txt; exit 11; }
grep -q "json, the depfile) is compared" page.txt

#!/bin/bash
# Fetch the headers that Debian's libopenmm-dev leaves out (Lepton, SFMT, asmjit, SWIG .i
# files) from Debian's own `openmm` source package, of exactly the installed version.
#
#   fetch-openmm-source-headers.sh DEST
#
# The deb-src entries are derived from this system's configured apt sources; nothing in
# the system's apt configuration is changed (private lists/cache under DEST/apt).
# Afterwards DEST/include holds lepton/, sfmt/, asmjit/ and DEST/swig the .i files.
set -euo pipefail
dest="$1"
mkdir -p "$dest"
dest="$(cd "$dest" && pwd)"

lib=$(readlink -f "$(ls /usr/lib/*/libOpenMM.so 2>/dev/null | head -n1)" || true)
[ -n "$lib" ] || { echo "fetch-openmm-source-headers: libOpenMM.so not found; install libopenmm-dev" >&2; exit 1; }
binpkg=$(dpkg-query -S "$lib" | head -n1 | cut -d: -f1)
srcpkg=$(dpkg-query -W -f='${source:Package}' "$binpkg")
version=$(dpkg-query -W -f='${source:Version}' "$binpkg")
stamp="$dest/.fetched-$srcpkg-$version"
if [ -f "$stamp" ] && [ -f "$dest/include/lepton/Parser.h" ]; then
    echo "OpenMM $version source headers already in $dest"
    exit 0
fi
echo "Fetching headers from Debian source package $srcpkg=$version (installed: $binpkg)"

apt="$dest/apt"
mkdir -p "$apt/lists/partial" "$apt/cache/archives/partial" "$apt/download"
srcfile="$apt/sources.list"
: > "$srcfile"
# One-line sources (sources.list, *.list): deb -> deb-src.
for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    sed -n 's/^[[:space:]]*deb[[:space:]]/deb-src /p' "$f" >> "$srcfile"
done
# deb822 sources (*.sources): each stanza's URIs/Suites/Components -> one-line deb-src.
for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    awk '
        function flush() {
            if (types ~ /(^| )deb( |$)/ && uris != "" && enabled != "no") {
                n = split(uris, u, " "); m = split(suites, s, " ");
                for (i = 1; i <= n; i++) for (j = 1; j <= m; j++) {
                    line = "deb-src";
                    if (signed != "") line = line " [signed-by=" signed "]";
                    print line " " u[i] " " s[j] " " comps;
                }
            }
            types = uris = suites = comps = signed = enabled = "";
        }
        /^[[:space:]]*#/ { next }
        /^[[:space:]]*$/ { flush(); next }
        { key = $1; sub(/:$/, "", key); $1 = ""; sub(/^ /, "", $0); val = $0 }
        key == "Types" { types = val }
        key == "URIs" { uris = val }
        key == "Suites" { suites = val }
        key == "Components" { comps = val }
        key == "Signed-By" { signed = val }
        key == "Enabled" { enabled = val }
        END { flush() }
    ' "$f" >> "$srcfile"
done
[ -s "$srcfile" ] || { echo "fetch-openmm-source-headers: no apt sources found to derive deb-src entries from" >&2; exit 1; }

aptopts=(-o Dir::Etc::SourceList="$srcfile" -o Dir::Etc::SourceParts=/dev/null
         -o Dir::State::Lists="$apt/lists" -o Dir::Cache="$apt/cache" -o APT::Sandbox::User=root)
if ! ls "$apt/download/${srcpkg}_"*.orig.tar.* >/dev/null 2>&1; then
    apt-get -q "${aptopts[@]}" update >&2
    (cd "$apt/download" && apt-get -q "${aptopts[@]}" source --download-only "$srcpkg=$version" >&2)
fi
dsc=$(ls "$apt/download/"*.dsc | head -n1)
dscversion=$(sed -n 's/^Version: //p' "$dsc")
if [ "$dscversion" != "$version" ]; then
    echo "fetch-openmm-source-headers: source package version $dscversion differs from installed $version" >&2
    exit 1
fi
orig=$(ls "$apt/download/${srcpkg}_"*.orig.tar.* | head -n1)

tmp="$dest/unpack"
rm -rf "$tmp" && mkdir -p "$tmp"
tar -xf "$orig" -C "$tmp" --wildcards \
    '*/libraries/lepton/include/*' '*/libraries/sfmt/include/*' '*/libraries/asmjit/*' \
    '*/wrappers/python/src/swig_doxygen/swig_lib/python/*'
top=$(ls "$tmp")
rm -rf "$dest/include" "$dest/swig"
mkdir -p "$dest/include" "$dest/swig"
cp -r "$tmp/$top/libraries/lepton/include/lepton" "$dest/include/"
cp -r "$tmp/$top/libraries/sfmt/include/sfmt" "$dest/include/" 2>/dev/null || cp -r "$tmp/$top/libraries/sfmt/include/"* "$dest/include/"
mkdir -p "$dest/include/asmjit" && cp -r "$tmp/$top/libraries/asmjit/"* "$dest/include/asmjit/"
cp -r "$tmp/$top/wrappers/python/src/swig_doxygen/swig_lib/python/"* "$dest/swig/"
rm -rf "$tmp"
touch "$stamp"
echo "OpenMM $version source headers installed in $dest"

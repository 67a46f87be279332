#!/usr/bin/env bash
# The Debian package, as a user gets it: builds it from BUILD_DIR with CPack, unpacks it into a
# scratch root with dpkg -x, and from a folder outside the source and build trees runs the
# installed ltlens-cli on a bundled experiment and an example plugin, takes a screenshot with the
# installed ltlens (which opens the bundled example by itself), and checks the launcher with
# desktop-file-validate and the file types with update-mime-database.
#   tests/package/test_deb.sh BUILD_DIR
set -euo pipefail
build=$(realpath "$1")
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
fail() { echo "test_deb: $*" >&2; exit 1; }

cpack -G DEB --config "$build/CPackConfig.cmake" -B "$scratch/pkg" > "$scratch/cpack.log" 2>&1 ||
    { cat "$scratch/cpack.log"; fail "cpack failed"; }
version=$(sed -n 's/^set(CPACK_PACKAGE_VERSION "\(.*\)")$/\1/p' "$build/CPackConfig.cmake")
deb="$scratch/pkg/ltlens_${version}_$(dpkg --print-architecture).deb"
[ -f "$deb" ] || { ls "$scratch/pkg"; fail "no package named ltlens_VERSION_ARCH.deb"; }
depends=$(dpkg-deb --field "$deb" Depends)
for lib in libqt6widgets6 libtorch libsqlite3 qt6-qpa-plugins libpython3; do
    [[ "$depends" == *"$lib"* ]] || fail "Depends lacks $lib: $depends"
done
echo "package: $(basename "$deb"), $(du -h "$deb" | cut -f1); Depends: $depends"

root="$scratch/root"
dpkg -x "$deb" "$root"
usr="$root/usr"
for f in bin/ltlens bin/ltlens-cli share/ltlens/experiments/ctf_paper.json \
    share/ltlens/policies/parking_target.pt share/ltlens/examples/environments/key_door/key_door.json \
    lib/ltlens/plugins/libkey_door.so lib/ltlens/ltlens-pyhost include/ltlens/environment.h \
    share/ltlens/examples/python/point_mass.py \
    share/applications/ltlens.desktop share/mime/packages/ltlens.xml \
    share/icons/hicolor/scalable/apps/ltlens.svg share/icons/hicolor/48x48/apps/ltlens.png \
    share/doc/ltlens/copyright; do
    [ -e "$usr/$f" ] || fail "the package has no /usr/$f"
done

cd "$scratch" # neither the source nor the build tree
cli="$usr/bin/ltlens-cli"
"$cli" examples > examples.txt
grep -q "^bundled data: $usr/share/ltlens\$" examples.txt || { cat examples.txt; fail "examples: not the package's data"; }
grep -q "ctf_paper  $usr/share/ltlens/experiments/ctf_paper.json" examples.txt || { cat examples.txt; fail "examples: no ctf_paper"; }
# A bundled experiment by name, and a formula's evaluation on it.
"$cli" evaluate ctf_paper --spec "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)" > evaluate.txt
grep -q "wkl" evaluate.txt || { cat evaluate.txt; fail "evaluate printed no wKL"; }
# The example plugin from the package's plugin folder, by its bare name.
"$cli" space "$usr/share/ltlens/examples/environments/key_door/key_door.json" > space.txt
grep -q "classes:" space.txt || { cat space.txt; fail "the key_door example did not load"; }
# The Python example, through the package's own host process.
"$cli" space "$usr/share/ltlens/examples/python/point_mass.json" > space-python.txt
grep -q "classes:" space-python.txt || { cat space-python.txt; fail "the Python example did not load"; }

QT_QPA_PLATFORM=offscreen "$usr/bin/ltlens" --size 1200x800 --screenshot shot.png 2> gui.txt ||
    { cat gui.txt; fail "the installed ltlens failed"; }
[ "$(stat -c %s shot.png)" -gt 20000 ] || fail "the screenshot is empty"

desktop-file-validate "$usr/share/applications/ltlens.desktop"
mkdir -p mime/packages
cp "$usr/share/mime/packages/ltlens.xml" mime/packages/
# Run as if the scratch folder were a data folder, so that it does not warn that it is not.
XDG_DATA_HOME="$scratch" XDG_DATA_DIRS="$scratch" update-mime-database "$scratch/mime" 2> mime.txt
[ ! -s mime.txt ] || { cat mime.txt; fail "update-mime-database complained"; }
grep -q "application/x-ltlens-store" mime/types || fail "no application/x-ltlens-store"
grep -q "application/x-ltlens-experiment+json" mime/types || fail "no experiment type"
echo "test_deb: the package installs and runs from $root"

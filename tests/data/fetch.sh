#!/bin/sh
# Fetches the real test volumes from Debian packages without installing them:
# `apt-get download` + `dpkg -x` into a temporary directory, then copies just
# the files the tests use into DEST (default: tests/data/cache beside this
# script), together with the committed detached NRRD header brainsmall.nhdr.
#
#   libvolpack1-dev           examples/brainsmall.den (128x128x84 uint8 after 62 bytes)
#   insighttoolkit5-examples  examples/Data/KmeansTest_T1UCharRaw.nii.gz (128x128x62 int16, 2x2x3 mm)
#   python3-nibabel           nibabel/tests/data/anatomical.nii (big-endian),
#                             functional.nii (scl_slope/scl_inter, 4-D),
#                             example4d.nii.gz (4-D)
#
# Idempotent: files already in DEST with the expected checksum are kept and
# their package is not downloaded again.  When apt is not usable (no apt-get,
# no network, no package lists) it says so and exits 0: the tests that need
# these files then skip with a message.
set -u

here=$(cd "$(dirname "$0")" && pwd)
dest=${1:-"$here/cache"}

# package | path inside the package | sha256 of the file (Debian 12)
manifest='libvolpack1-dev|usr/share/doc/libvolpack1-dev/examples/brainsmall.den|eebfa050a1775f556718c2c9716cb624bc2270392e82176b1ce4812b36d4f286
insighttoolkit5-examples|usr/share/doc/insighttoolkit5-examples/examples/Data/KmeansTest_T1UCharRaw.nii.gz|e0e5975587f3f7916804bdd317c493cdb99cdb3703bf2671d458528f62510327
python3-nibabel|usr/lib/python3/dist-packages/nibabel/tests/data/anatomical.nii|1c089f37b6597a38bb4157a1e1b3f7f13f1bc9d4e7a8cfdfaf91d85cd8f66594
python3-nibabel|usr/lib/python3/dist-packages/nibabel/tests/data/functional.nii|0591d9f8c21f1a0af46567c47f96307ae8faf6b70771a881f4cc477502af7b26
python3-nibabel|usr/lib/python3/dist-packages/nibabel/tests/data/example4d.nii.gz|42097dfbab9d2a036b41ae5c97a359591cf2cf5c3f8dc6ca6455c0b8a7f22696'

say() { echo "fetch.sh: $*"; }

mkdir -p "$dest" || { say "cannot create $dest"; exit 1; }
cp "$here/brainsmall.nhdr" "$dest/brainsmall.nhdr" || exit 1

have_sha=true
command -v sha256sum >/dev/null 2>&1 || have_sha=false
is_current() {  # file sha
  [ -f "$1" ] || return 1
  $have_sha || return 0
  [ "$(sha256sum "$1" | cut -d' ' -f1)" = "$2" ]
}

# Packages with at least one file missing or changed.
needed=$(echo "$manifest" | while IFS='|' read -r pkg path sha; do
  is_current "$dest/$(basename "$path")" "$sha" || echo "$pkg"
done | sort -u)

if [ -z "$needed" ]; then
  say "all test volumes present in $dest"
  exit 0
fi

if ! command -v apt-get >/dev/null 2>&1 || ! command -v dpkg >/dev/null 2>&1; then
  say "apt-get/dpkg not available; test volumes not fetched (tests that need them will skip)"
  exit 0
fi

work=$(mktemp -d) || exit 1
trap 'rm -rf "$work"' EXIT INT TERM
# apt drops privileges to _apt for downloads; let it write here.
chmod 755 "$work" 2>/dev/null

download() {
  (cd "$work" && apt-get download -q $needed) >"$work/apt.log" 2>&1
}
ok=false
if download; then
  ok=true
elif [ "$(id -u)" = 0 ]; then
  # A fresh container may have no package lists yet.
  say "apt-get download failed; updating package lists and retrying"
  apt-get update -q >"$work/update.log" 2>&1 && download && ok=true
fi
if ! $ok || ! ls "$work"/*.deb >/dev/null 2>&1; then
  say "apt-get download of '$needed' failed; test volumes not fetched (tests that need them will skip):"
  tail -n 3 "$work/apt.log" | sed 's/^/  /'
  exit 0
fi

for deb in "$work"/*.deb; do
  dpkg -x "$deb" "$work/root" || { say "dpkg -x $deb failed"; exit 1; }
done

echo "$manifest" | while IFS='|' read -r pkg path sha; do
  name=$(basename "$path")
  case " $(echo $needed) " in *" $pkg "*) ;; *) continue ;; esac
  if [ ! -f "$work/root/$path" ]; then
    say "$pkg does not contain $path (package changed?)"
    continue
  fi
  cp "$work/root/$path" "$dest/$name.tmp" && mv "$dest/$name.tmp" "$dest/$name"
  if ! is_current "$dest/$name" "$sha"; then
    say "warning: $name differs from the checksum the tests were written for"
  fi
  say "fetched $name"
done
exit 0

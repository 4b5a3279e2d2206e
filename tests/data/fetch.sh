#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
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
#   python3-pydicom           pydicom/data/test_files: dicomdirtests/98892001/CT5N (a
#                             5-slice CT series, 16x16 int16, to pydicom-ct5n/),
#                             CT_small.dcm, and MR_small.dcm in five encodings
#                             (native little and big endian, RLE, JPEG-LS,
#                             JPEG 2000), each in a directory of its own
#
# A fourth manifest field, where given, is the file's path under DEST (a DICOM
# series is a directory); otherwise the file keeps its name at the top of DEST.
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
python3-nibabel|usr/lib/python3/dist-packages/nibabel/tests/data/example4d.nii.gz|42097dfbab9d2a036b41ae5c97a359591cf2cf5c3f8dc6ca6455c0b8a7f22696
python3-pydicom|usr/lib/python3/dist-packages/pydicom/data/test_files/dicomdirtests/98892001/CT5N/2062|27f8126485634a817f0941cc727094e8cfacb18341fbc317d175ff373804118b|pydicom-ct5n/2062
python3-pydicom|usr/lib/python3/dist-packages/pydicom/data/test_files/dicomdirtests/98892001/CT5N/2392|02b0af20eeae95f6d42554c53a630babaa5ed2519657208137d3c7418b6acb81|pydicom-ct5n/2392
python3-pydicom|usr/lib/python3/dist-packages/pydicom/data/test_files/dicomdirtests/98892001/CT5N/2693|6020fdffd513017e7b2d5dc52435b2bbf27209aabee183a30207a149dccecb2e|pydicom-ct5n/2693
python3-pydicom|usr/lib/python3/dist-packages/pydicom/data/test_files/dicomdirtests/98892001/CT5N/3023|4f7f4f2b3c79acdd5e0fc23fdd9f6bae6e6da9dccfadd1f9147b7bff53756653|pydicom-ct5n/3023
python3-pydicom|usr/lib/python3/dist-packages/pydicom/data/test_files/dicomdirtests/98892001/CT5N/3353|5eaa662118b8d87601a14231893cb7ecf1737a434c95120cfb4076cfce667b18|pydicom-ct5n/3353
python3-pydicom|usr/lib/python3/dist-packages/pydicom/data/test_files/CT_small.dcm|3dd31e5cc835b3f2cdd46c9da1982f59251e78518fefa8163d914631c66437d6|pydicom-ct-small/CT_small.dcm
python3-pydicom|usr/lib/python3/dist-packages/pydicom/data/test_files/MR_small.dcm|3f27d1c22f1a66e80d7bb7c911e8610fd0bb70325a76746a7adb1c0ddefcf2bb|pydicom-mr/MR_small.dcm
python3-pydicom|usr/lib/python3/dist-packages/pydicom/data/test_files/MR_small_bigendian.dcm|3e4c8c9fe70de4f3be149bbd673fa56f211c8e8e2ff9bac63f70f9dc31b5d108|pydicom-mr-bigendian/MR_small_bigendian.dcm
python3-pydicom|usr/lib/python3/dist-packages/pydicom/data/test_files/MR_small_RLE.dcm|2e5cb60878dc0acc494298ccdad28fce2cf14c51096e5d8cedab40248ea02e6c|pydicom-mr-rle/MR_small_RLE.dcm
python3-pydicom|usr/lib/python3/dist-packages/pydicom/data/test_files/MR_small_jpeg_ls_lossless.dcm|b2b69dd2ae854bf7dfada6745709cd5d8a4573ea12387adbbdc56e8be6056206|pydicom-mr-jpeg-ls/MR_small_jpeg_ls_lossless.dcm
python3-pydicom|usr/lib/python3/dist-packages/pydicom/data/test_files/MR_small_jp2klossless.dcm|4c0049e0355b560c8c846538d827afbdae5311b20fc5e5a93a3892e109bb140d|pydicom-mr-jpeg2000/MR_small_jp2klossless.dcm'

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
needed=$(echo "$manifest" | while IFS='|' read -r pkg path sha target; do
  is_current "$dest/${target:-$(basename "$path")}" "$sha" || echo "$pkg"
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

echo "$manifest" | while IFS='|' read -r pkg path sha target; do
  name=${target:-$(basename "$path")}
  mkdir -p "$dest/$(dirname "$name")" || exit 1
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

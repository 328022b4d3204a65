#!/usr/bin/env bash
# Installs Sweet Home 3D's Debian packages (the nine example homes and the furniture models the
# `sh3d:` scenes of tlo2m-sim read) and prints where their files are. Idempotent: packages that are
# already installed are not reinstalled. Nothing of theirs is ever committed to this repository.
#
# Usage: scripts/setup-sh3d.sh            (as root, or with sudo available)
#        scripts/setup-sh3d.sh --extract DIR
#            downloads only the `sweethome3d` package (17 MB: its jar holds the nine example homes
#            and every model they use) and unpacks it under DIR without installing it or its Java
#            dependencies; then `export TLO2M_SH3D_DIR=DIR/usr/share/sweethome3d`. CI uses this.
# The simulator finds the files at /usr/share/sweethome3d, or where TLO2M_SH3D_DIR points.
set -euo pipefail

if [[ "${1:-}" == "--extract" ]]; then
    dest="${2:?usage: setup-sh3d.sh --extract DIR}"
    jar="$dest/usr/share/sweethome3d/sweethome3d.jar"
    if [[ -f "$jar" ]]; then
        echo "setup-sh3d: $jar already there"
        exit 0
    fi
    mkdir -p "$dest"
    work=$(mktemp -d)
    trap 'rm -rf "$work"' EXIT
    if ! (cd "$work" && apt-get download sweethome3d >/dev/null 2>&1); then
        apt-get update -qq
        (cd "$work" && apt-get download sweethome3d)
    fi
    dpkg-deb -x "$work"/sweethome3d_*.deb "$dest"
    echo "setup-sh3d: unpacked $jar"
    exit 0
fi

PACKAGES=(sweethome3d sweethome3d-furniture)
SH3D_DIR="${TLO2M_SH3D_DIR:-/usr/share/sweethome3d}"

missing=()
for pkg in "${PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$pkg")
    fi
done

if ((${#missing[@]} > 0)); then
    if [[ $(id -u) -eq 0 ]]; then
        SUDO=()
    elif command -v sudo >/dev/null; then
        SUDO=(sudo)
    else
        echo "setup-sh3d: need root (or sudo) to install: ${missing[*]}" >&2
        exit 1
    fi
    echo "setup-sh3d: installing ${missing[*]}"
    "${SUDO[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${SUDO[@]}" apt-get install -y -qq --no-install-recommends \
        "${missing[@]}"
else
    echo "setup-sh3d: ${PACKAGES[*]} already installed"
fi

if [[ ! -d "$SH3D_DIR" ]]; then
    echo "setup-sh3d: $SH3D_DIR not found after installation" >&2
    exit 1
fi

echo "install location: $SH3D_DIR"
echo "jars (the example homes and the default catalogue are inside SweetHome3D.jar):"
find "$SH3D_DIR" /usr/share/java -maxdepth 2 -iname '*sweethome*.jar' 2>/dev/null | sort -u | sed 's/^/  /'
echo "example homes (.sh3d files):"
find "$SH3D_DIR" -iname '*.sh3d' 2>/dev/null | sort | sed 's/^/  /'
echo "furniture libraries (.sh3f files):"
find /usr/share -iname '*.sh3f' 2>/dev/null | sort | sed 's/^/  /'

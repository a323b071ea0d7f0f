#!/usr/bin/env bash
# The format benchmark of the README (issue #14): one volume as raw, gzip NIfTI, OME-Zarr blosc
# and chunked HDF5, written by numpy, nibabel, zarr and h5py, rendered by 2 local agents; time
# to the first frame, steady frame time, peak RSS, the same image; then the LOD study.
# Installs the writers' Debian packages if they are missing. Arguments go to formats.py:
#   tools/bench/formats.sh [--size N] [--frames F] [--runs R] [--agents POOL]
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
missing=()
for p in time python3-numpy python3-nibabel python3-zarr python3-numcodecs python3-h5py; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
exec /usr/bin/python3 "$here/tools/bench/formats.py" "$@"

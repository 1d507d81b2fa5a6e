#!/usr/bin/env bash
# Fetches cmocka's Debian source package (bookworm) into build/target-deps/ with a private apt
# sources list, leaving the system's apt configuration alone. Idempotent: does nothing when the
# unpacked source is already there. Prints the source directory.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
deps=${ROV_TARGET_DEPS:-$root/build/target-deps}
mkdir -p "$deps"
existing=$(find "$deps" -maxdepth 1 -type d -name 'cmocka-1.*' | head -n 1)
if [ -n "$existing" ] && [ -f "$existing/CMakeLists.txt" ]; then
  echo "$existing"
  exit 0
fi
apt_dir=$deps/apt
mkdir -p "$apt_dir/lists/partial" "$apt_dir/archives/partial" "$apt_dir/cache"
echo "deb-src http://deb.debian.org/debian bookworm main" > "$apt_dir/sources.list"
opts=(-o "Dir::Etc::SourceList=$apt_dir/sources.list" -o "Dir::Etc::SourceParts=-"
      -o "Dir::State::Lists=$apt_dir/lists" -o "Dir::Cache=$apt_dir/cache"
      -o "Dir::Cache::Archives=$apt_dir/archives"
      -o "APT::Sandbox::User=root" -o "Debug::NoLocking=1")
apt-get "${opts[@]}" -qq update >&2
( cd "$deps" && apt-get "${opts[@]}" -qq source --download-only cmocka >&2 )
tarball=$(find "$deps" -maxdepth 1 -name 'cmocka_*.orig.tar.*' | head -n 1)
[ -n "$tarball" ] || { echo "fetch_cmocka: no cmocka source tarball" >&2; exit 1; }
tar -C "$deps" -xf "$tarball"
existing=$(find "$deps" -maxdepth 1 -type d -name 'cmocka-1.*' | head -n 1)
[ -f "$existing/CMakeLists.txt" ] || { echo "fetch_cmocka: unpack failed" >&2; exit 1; }
echo "$existing"

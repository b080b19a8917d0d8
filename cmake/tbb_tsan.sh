#!/usr/bin/env bash
# Builds oneTBB with ThreadSanitizer into PREFIX (once; reused after):
#   bash cmake/tbb_tsan.sh PREFIX
# Debian's libtbb is not instrumented, so TSan cannot see its hand-offs
# between threads and reports every write before a parallel_for that a
# worker reads inside it. The source is Debian's own package of the
# library the project links (onetbb, bookworm), fetched with apt-get source
# through a private sources list (the system's apt configuration is not
# touched) and unpacked with its Debian patches by dpkg-source.
set -euo pipefail
prefix="$1"
if [ -f "$prefix/lib/cmake/TBB/TBBConfig.cmake" ]; then exit 0; fi
work="$prefix.src"
rm -rf "$work" && mkdir -p "$work/lists/partial"
cd "$work"
echo "deb-src http://deb.debian.org/debian bookworm main" > sources.list
apt_opts=(-o Dir::Etc::SourceList="$work/sources.list" -o Dir::Etc::SourceParts=/dev/null
          -o Dir::State::Lists="$work/lists" -o Debug::NoLocking=1)
apt-get -qq "${apt_opts[@]}" update
apt-get -qq "${apt_opts[@]}" source --download-only onetbb 2>/dev/null
# apt verified the files against the signed Sources index; dpkg-source
# has no keyring for the .dsc signature itself.
dpkg-source -x onetbb_*.dsc src >/dev/null 2>&1
cmake -S src -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTBB_SANITIZE=thread -DTBB_TEST=OFF \
  -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF -DTBBMALLOC_BUILD=OFF -DCMAKE_INSTALL_PREFIX="$prefix" >/dev/null
cmake --build build -j2 >/dev/null
cmake --install build >/dev/null
rm -rf "$work"

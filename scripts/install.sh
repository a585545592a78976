#!/usr/bin/env bash
# Installs the built tree into /usr/local (run by scripts/setup.sh): the `nauplius` program,
# the libraries, headers and CMake package (find_package(nauplius)), and the Python package
# for Debian's python3 (/usr/local/lib/python3.X/dist-packages/nauplius).
#
# When the `python3` first on PATH is another interpreter of the same version (pyenv, a
# venv), a nauplius.pth in its site-packages makes `import nauplius` work there too; it also
# adds Debian's dist-packages (NumPy, matplotlib), which are built for that same version.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "$(id -u)" -eq 0 ]; then as_root=(); else as_root=(sudo); fi
"${as_root[@]}" cmake --install build > /dev/null
/usr/bin/python3 -c "import nauplius" || { echo "install: Debian's python3 cannot import nauplius" >&2; exit 1; }
other=$(command -v python3 || true)
if [ -n "$other" ] && [ "$(readlink -f "$other")" != "$(readlink -f /usr/bin/python3)" ] &&
   ! "$other" -c "import nauplius" 2> /dev/null; then
  version=$(/usr/bin/python3 -c 'import sys; print("%d.%d" % sys.version_info[:2])')
  if [ "$("$other" -c 'import sys; print("%d.%d" % sys.version_info[:2])')" = "$version" ]; then
    site=$("$other" -c 'import site; print(site.getsitepackages()[0])')
    printf '%s\n' "/usr/local/lib/python$version/dist-packages" /usr/lib/python3/dist-packages \
      > "$site/nauplius.pth"
    echo "install: $other (Python $version) finds nauplius through $site/nauplius.pth"
  else
    echo "install: $other is Python $("$other" -V 2>&1); use /usr/bin/python3 for import nauplius" >&2
  fi
fi

#!/usr/bin/env bash
# The Python API reference of the user guide: pdoc's HTML of the installed `vibrobot` package,
# from its docstrings (the Python modules' and the native module's, with their signatures),
# written into the built guide as docs/book/python-api/.
#
#   mdbook build docs && docs/pyapi.sh VENV/bin/python && python3 docs/linkcheck.py
#
# PYTHON must have the vibrobot wheel and pdoc installed (.ci/run pins pdoc's version).
# `mdbook build` empties docs/book, so this runs after it. Before writing the pages it checks
# that every public name the reference shows (the classes and functions of `vibrobot.__all__`,
# those `vibrobot.distributed` defines, and the public methods and properties of those
# classes) has a docstring of its own,
# so that a new function without one fails here rather than showing up empty.
set -euo pipefail
python=${1:?usage: docs/pyapi.sh PYTHON (an interpreter with the vibrobot wheel and pdoc installed)}
if [[ $python == */* ]]; then
  # A path, relative to the caller's directory: made absolute (symlinks kept, so a virtual
  # environment's interpreter stays its own) before the script changes directory.
  python="$(cd "$(dirname "$python")" && pwd)/$(basename "$python")"
fi
cd "$(dirname "$0")/.."
book="$PWD/docs/book"
out="$book/python-api"
if [[ ! -f "$book/index.html" ]]; then
  echo "docs/pyapi.sh: $book/index.html is missing: run \`mdbook build docs\` first" >&2
  exit 1
fi

# From /, so that the installed package is imported, never a folder of the working directory.
cd /
"$python" - <<'EOF'
import inspect
import sys

import vibrobot
import vibrobot.distributed

if not hasattr(vibrobot, "_vibrobot"):
    sys.exit("docs/pyapi.sh: the vibrobot package has no native module: install the wheel")
missing = []

def public(module):
    """What pdoc shows of a module: `__all__`, else the public names it defines."""
    if hasattr(module, "__all__"):
        return [(n, getattr(module, n)) for n in module.__all__]
    return [(n, o) for n, o in vars(module).items()
            if not n.startswith("_") and getattr(o, "__module__", None) == module.__name__]


for module in (vibrobot, vibrobot.distributed):
    for name, obj in public(module):
        if not (inspect.isclass(obj) or callable(obj)):
            continue  # a constant: pdoc shows the docstring under its assignment, if any
        if not (obj.__doc__ or "").strip():
            missing.append(f"{module.__name__}.{name}")
        if inspect.isclass(obj):
            for attr, member in vars(obj).items():
                if attr.startswith("_"):
                    continue
                if isinstance(member, (staticmethod, classmethod)):
                    member = member.__func__
                if not (getattr(member, "__doc__", None) or "").strip():
                    missing.append(f"{module.__name__}.{name}.{attr}")
if missing:
    sys.exit("docs/pyapi.sh: public names without a docstring: " + ", ".join(missing))
EOF

version=$("$python" -c 'import vibrobot; print(vibrobot.__version__)')
rm -rf "$out"
"$python" -m pdoc --docformat restructuredtext --no-show-source \
  --footer-text "vibrobot $version" -o "$out" vibrobot vibrobot.distributed
for page in vibrobot.html vibrobot/distributed.html; do
  if [[ ! -s "$out/$page" ]]; then
    echo "docs/pyapi.sh: pdoc wrote no $out/$page" >&2
    exit 1
  fi
done
echo "docs/pyapi.sh: the Python API reference of vibrobot $version in $out"

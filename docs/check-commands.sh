#!/usr/bin/env bash
# Runs the shell commands of the README and of the guide's task chapters, as written, in a fresh
# clone of this repository's HEAD, and fails if one fails.
#
#   docs/check-commands.sh                 # `vibrobot` is $VIBROBOT (default target/release/vibrobot)
#   docs/check-commands.sh --cargo         # also the cargo commands (build, test, install: long)
#   docs/check-commands.sh --python        # also the Python package's install (builds the wheel)
#
# Commands come from the ```sh blocks of the files below, one per line (a trailing backslash
# joins lines; comment lines are skipped). Without --cargo, `cargo run --release -- ARGS` runs
# as `vibrobot ARGS` and the other cargo commands are listed as skipped. `vibrobot serve` runs
# for 5 s (it serves until stopped). Lines that need a cluster ($SLURM_ARRAY_TASK_ID,
# $JOB_COMPLETION_INDEX, /shared) and a job script's own lines are skipped and listed.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
cargo_too=0 python_too=0
for a in "$@"; do
    case $a in
        --cargo) cargo_too=1 ;;
        --python) python_too=1 ;;
        *) echo "usage: $0 [--cargo] [--python]" >&2; exit 2 ;;
    esac
done
bin=${VIBROBOT:-target/release/vibrobot}
[[ $bin == /* ]] || bin="$repo/$bin"
files=(README.md docs/src/getting-started.md docs/src/scenarios.md docs/src/models/multibody.md
       docs/src/studies/*.md docs/src/python.md docs/src/page.md docs/src/clusters.md)

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
git clone -q "$repo" "$work/clone"
mkdir -p "$work/bin"
if ((python_too)); then
    python3 -m venv "$work/venv"                 # the guide's `python3 -m venv .venv && . .venv/bin/activate`
    export PATH="$work/venv/bin:$PATH"
fi
if ((cargo_too)); then
    export CARGO_TARGET_DIR="$work/clone/target"
    export PATH="$work/cargo/bin:$PATH"      # where `cargo install --path` puts vibrobot, below
    export CARGO_INSTALL_ROOT="$work/cargo"
else
    [[ -x $bin ]] || { echo "check-commands.sh: no binary at $bin (set VIBROBOT, or use --cargo)" >&2; exit 1; }
    ln -s "$bin" "$work/bin/vibrobot"
    export PATH="$work/bin:$PATH"
fi

python3 - "${files[@]}" >"$work/commands" <<'PY'
import re, sys
for name in sys.argv[1:]:
    text = open(name, encoding="utf-8").read()
    for block in re.findall(r"```sh\n(.*?)```", text, flags=re.S):
        line = ""
        for raw in block.splitlines():
            if raw.rstrip().endswith("\\"):
                line += raw.rstrip()[:-1] + " "
                continue
            line += raw
            if line.strip() and not line.lstrip().startswith("#"):
                print(f"{name}\t{line.strip()}")
            line = ""
PY

pass=0 fail=0 skip=0
cd "$work/clone"
while IFS=$'\t' read -r file cmd; do
    run=$cmd reason=
    case $cmd in
        *SLURM_ARRAY_TASK_ID*|*JOB_COMPLETION_INDEX*|*/shared/*|"set -euo pipefail") reason="needs a cluster" ;;
        "cargo run --release -- "*) ((cargo_too)) || run="vibrobot ${cmd#cargo run --release -- }" ;;
        cargo\ *) ((cargo_too)) || reason="cargo (use --cargo)" ;;
        python3\ -m\ venv*) reason="the virtual environment (made by this script with --python)" ;;
        *pip\ install*|python\ *) ((python_too)) || reason="Python (use --python)" ;;
    esac
    if [[ -n $reason ]]; then
        echo "SKIP  [$file] $cmd  ($reason)"; skip=$((skip + 1)); continue
    fi
    started=$SECONDS
    if [[ $run == "vibrobot serve"* ]]; then
        status=0; timeout 5 bash -c "$run" >"$work/log" 2>&1 </dev/null || status=$?
        grep -q 'http://' "$work/log" && ((status == 124)) && status=0
    else
        status=0; timeout 600 bash -c "$run" >"$work/log" 2>&1 </dev/null || status=$?
    fi
    if ((status == 0)); then
        echo "ok    [$file] $cmd  ($((SECONDS - started)) s)"; pass=$((pass + 1))
    else
        echo "FAIL  [$file] $cmd  (exit $status)"; sed 's/^/      /' "$work/log" | tail -20
        fail=$((fail + 1))
    fi
done <"$work/commands"
if ((python_too)); then    # the Python chapter's API example, as one script
    python3 - docs/src/python.md >"$work/example.py" <<'PY'
import re, sys
print(re.findall(r"```python\n(.*?)```", open(sys.argv[1], encoding="utf-8").read(), flags=re.S)[0])
PY
    if python "$work/example.py" >"$work/log" 2>&1; then
        echo "ok    [docs/src/python.md] the API example"; pass=$((pass + 1))
    else
        echo "FAIL  [docs/src/python.md] the API example"; tail -20 "$work/log"; fail=$((fail + 1))
    fi
fi
echo "$pass passed, $fail failed, $skip skipped"
((fail == 0))

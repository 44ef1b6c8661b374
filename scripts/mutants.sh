#!/usr/bin/env bash
# A sampled mutation score for the modules whose tests guard the numbers
# (docs/testing.md): the sampling core, the transmittance estimators, the
# per-cell statistics, the stop rule's coverage, compare's hypothesis tests
# and the quadrature.
#
# A full cargo-mutants run over these files is well over a thousand mutants,
# each a rebuild and a test run; this script measures a random sample
# instead. It exports HEAD into a scratch tree with its own target dir,
# lists every mutant of the files below (`cargo mutants --list --json
# --diff`), shuffles the list with a fixed seed and runs the mutants in that
# order: it applies a mutant's diff, builds and runs the tests of the
# mutant's module only (`cargo test --profile mutants`, under a timeout)
# and restores the file, until the sample is done or the time budget is
# spent. (It applies the diffs itself because cargo-mutants 27.1's --re
# does not filter its "delete field" mutants.) A prefix of a random permutation is
# a simple random sample, so stopping at the budget keeps the sample
# unbiased; the score's interval is Clopper–Pearson's.
#
# Usage: scripts/mutants.sh [--seed S] [--sample N] [--budget MINUTES]
#                           [--timeout SECONDS] [--scratch DIR] [--only LIST]
#        scripts/mutants.sh --score DIR   (re-print the score of a run)
# --only LIST runs just the sample positions in LIST (a file of numbers,
# one a line), e.g. to rerun the survivors of an earlier run after new
# tests; the results go to the same results.tsv, later lines winning.
#
# Needs cargo-mutants (`cargo install cargo-mutants`) and python3. Run it
# under `nice -n 19` on a shared machine.
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$PWD

SEED=20
SAMPLE=200
BUDGET=90
TIMEOUT=300
SCRATCH=${TMPDIR:-/tmp}/mediabench-mutants
ONLY=
SCORE_ONLY=
while [ $# -gt 0 ]; do
    case $1 in
        --seed) SEED=$2; shift 2 ;;
        --sample) SAMPLE=$2; shift 2 ;;
        --budget) BUDGET=$2; shift 2 ;;
        --timeout) TIMEOUT=$2; shift 2 ;;
        --scratch) SCRATCH=$2; shift 2 ;;
        --only) ONLY=$(realpath "$2"); shift 2 ;;
        --score) SCORE_ONLY=$2; shift 2 ;;
        *) echo "unknown argument $1" >&2; exit 2 ;;
    esac
done

# The files measured, by module.
FILES=(
    'src/sampling/**/*.rs'
    'src/transmittance/*.rs'
    'src/stats/*.rs'
    'src/coverage/*.rs'
    'src/compare/hypothesis.rs'
    'src/reference/quadrature.rs'
)

# The module a mutant's file belongs to.
module_of() {
    case $1 in
        src/sampling/*) echo sampling ;;
        src/transmittance/*) echo transmittance ;;
        src/stats/*) echo stats ;;
        src/coverage/*) echo coverage ;;
        src/compare/hypothesis.rs) echo hypothesis ;;
        src/reference/quadrature.rs) echo quadrature ;;
        *) echo other ;;
    esac
}

# The tests each module's mutants run: the crate's unit tests (all of them,
# about a second) and the integration tests that exercise the module.
tests_of() {
    case $1 in
        sampling) echo --lib --test method1 --test method2 --test method3 --test chi2 \
            --test replay --test intervals --test strength_sampling --test radiance --test validation ;;
        transmittance) echo --lib --test transmittance --test transmittance_edges --test transmittance_scenes \
            --test strength_transmittance --test povray_shadow ;;
        stats) echo --lib --test strength_stats ;;
        coverage) echo --lib --test coverage --test strength_coverage ;;
        hypothesis) echo --lib --test strength_hypothesis ;;
        quadrature) echo --lib --test reference ;;
    esac
}

score() {
    python3 - "$1" <<'EOF'
import math, sys
rows = {}
for line in open(sys.argv[1] + "/results.tsv"):
    pos, module, outcome, secs, name = line.rstrip("\n").split("\t", 4)
    rows[int(pos)] = (module, outcome, float(secs), name)

def cdf(k, n, p):
    return sum(math.comb(n, i) * p**i * (1 - p)**(n - i) for i in range(k + 1))

def clopper_pearson(k, n, conf=0.90):
    # Two-sided: each tail alpha/2; the lower bound is then a one-sided
    # (1 - alpha/2) bound.
    a = (1 - conf) / 2
    def solve(f):
        lo, hi = 0.0, 1.0
        for _ in range(100):
            mid = (lo + hi) / 2
            if f(mid): hi = mid
            else: lo = mid
        return (lo + hi) / 2
    lower = 0.0 if k == 0 else solve(lambda p: 1 - cdf(k - 1, n, p) >= a)
    upper = 1.0 if k == n else solve(lambda p: cdf(k, n, p) <= a)
    return lower, upper

# Killed: caught by a failing test, or the test run timed out. Unviable
# mutants (they do not build) and build timeouts are not in the score.
groups = {}
for module, outcome, secs, name in rows.values():
    groups.setdefault(module, []).append(outcome)
groups_all = [o for v in groups.values() for o in v]
print(f"{'module':<14}{'killed':>8}{'scored':>8}{'unviable':>10}{'score':>8}   90% interval")
for module in sorted(groups) + ["all"]:
    out = groups_all if module == "all" else groups[module]
    k = sum(o in ("caught", "timeout") for o in out)
    n = sum(o in ("caught", "timeout", "missed") for o in out)
    u = sum(o in ("unviable", "build-timeout") for o in out)
    if n:
        lo, hi = clopper_pearson(k, n)
        print(f"{module:<14}{k:>8}{n:>8}{u:>10}{k / n:>8.1%}   [{lo:.1%}, {hi:.1%}]")
    else:
        print(f"{module:<14}{k:>8}{n:>8}{u:>10}       -")
secs = sum(r[2] for r in rows.values())
print(f"\n{len(rows)} mutants run, {secs / 60:.1f} min of mutant builds and tests")
missed = sorted((p, r) for p, r in rows.items() if r[1] == "missed")
if missed:
    print("\nsurvivors:")
    for p, r in missed:
        print(f"  #{p} {r[3]}")
EOF
}

if [ -n "$SCORE_ONLY" ]; then
    score "$SCORE_ONLY"
    exit 0
fi

COMMIT=$(git rev-parse HEAD)
if [ -n "$(git status --porcelain --untracked-files=no)" ]; then
    echo "note: the work tree has changes; the run measures the commit $COMMIT" >&2
fi
mkdir -p "$SCRATCH"
OUT=$SCRATCH/run
mkdir -p "$OUT/logs"
# The scratch tree is HEAD exactly, its target dir kept between runs so
# that builds stay incremental: only files whose content changed are
# replaced (keeping the others' times), and files HEAD lacks are removed.
rm -rf "$SCRATCH/export"
mkdir -p "$SCRATCH/export" "$SCRATCH/src-tree"
git archive "$COMMIT" | tar -x -C "$SCRATCH/export"
python3 - "$SCRATCH/export" "$SCRATCH/src-tree" <<'EOF'
import filecmp, os, shutil, sys
src, dst = sys.argv[1], sys.argv[2]
keep = set()
for root, dirs, files in os.walk(src):
    for f in files:
        rel = os.path.relpath(os.path.join(root, f), src)
        keep.add(rel)
        a, b = os.path.join(src, rel), os.path.join(dst, rel)
        if not os.path.exists(b) or not filecmp.cmp(a, b, shallow=False):
            os.makedirs(os.path.dirname(b), exist_ok=True)
            shutil.copy2(a, b)
for root, dirs, files in os.walk(dst):
    for f in files:
        rel = os.path.relpath(os.path.join(root, f), dst)
        if rel not in keep:
            os.remove(os.path.join(dst, rel))
EOF
cd "$SCRATCH/src-tree"
export CARGO_TARGET_DIR=$SCRATCH/target

file_args=()
for f in "${FILES[@]}"; do file_args+=(--file "$f"); done
cargo mutants --list --json --diff "${file_args[@]}" > "$OUT/all.json"
# The order: names sorted, then shuffled with the seed; each mutant's diff
# is kept as diffs/POSITION.diff.
rm -rf "$OUT/diffs"
mkdir -p "$OUT/diffs"
python3 - "$SEED" "$OUT/all.json" "$OUT/diffs" > "$OUT/order.txt" <<'EOF'
import json, random, sys
seed, path, diffs = int(sys.argv[1]), sys.argv[2], sys.argv[3]
mutants = sorted(json.load(open(path)), key=lambda m: m["name"])
random.Random(seed).shuffle(mutants)
for i, m in enumerate(mutants, 1):
    open(f"{diffs}/{i}.diff", "w").write(m["diff"])
    print(m["name"])
EOF
TOTAL=$(wc -l < "$OUT/order.txt")
{
    echo "commit $COMMIT"
    echo "mutants listed $TOTAL; seed $SEED; sample $SAMPLE; budget $BUDGET min; timeout $TIMEOUT s"
    echo "cargo-mutants $(cargo mutants --version)"
} | tee "$OUT/header.txt"

START=$(date +%s)
pos=0
while IFS= read -r name; do
    pos=$((pos + 1))
    [ "$pos" -gt "$SAMPLE" ] && break
    if [ -n "$ONLY" ]; then
        grep -qx "$pos" "$ONLY" || continue
    elif [ -f "$OUT/results.tsv" ] && cut -f1 "$OUT/results.tsv" | grep -qx "$pos"; then
        continue # already measured (a resumed run)
    fi
    if [ $(( $(date +%s) - START )) -ge $((BUDGET * 60)) ]; then
        echo "time budget of $BUDGET min spent after $((pos - 1)) sample positions"
        break
    fi
    file=${name%%:*}
    module=$(module_of "$file")
    # Only these targets are built; ones that do not exist are left out.
    targets=()
    read -ra wanted <<< "$(tests_of "$module")"
    i=0
    while [ $i -lt ${#wanted[@]} ]; do
        if [ "${wanted[$i]}" = --test ]; then
            t=${wanted[$((i + 1))]}
            [ -f "tests/$t.rs" ] && targets+=(--test "$t")
            i=$((i + 2))
        else
            targets+=("${wanted[$i]}")
            i=$((i + 1))
        fi
    done
    # Apply the mutant's diff, build the module's tests, run them, and put
    # the file back (touched, so that the next build sees it).
    t0=$(date +%s)
    cp "$file" "$OUT/original.rs"
    if ! patch -s "$file" < "$OUT/diffs/$pos.diff" > "$OUT/last.log" 2>&1; then
        cp "$OUT/original.rs" "$file"
        touch "$file"
        echo "#$pos: the diff does not apply, see $OUT/last.log" >&2
        continue
    fi
    set +e
    timeout "$TIMEOUT" cargo test --profile mutants --no-run "${targets[@]}" >> "$OUT/last.log" 2>&1
    rc=$?
    if [ $rc -eq 124 ]; then
        outcome=build-timeout
    elif [ $rc -ne 0 ]; then
        outcome=unviable
    else
        # --no-fail-fast: the log then shows every test the mutant fails.
        timeout "$TIMEOUT" cargo test --profile mutants --no-fail-fast "${targets[@]}" >> "$OUT/last.log" 2>&1
        rc=$?
        if [ $rc -eq 0 ]; then outcome=missed
        elif [ $rc -eq 124 ]; then outcome=timeout
        else outcome=caught
        fi
    fi
    set -e
    cp "$OUT/original.rs" "$file"
    touch "$file"
    t1=$(date +%s)
    cp "$OUT/last.log" "$OUT/logs/$pos.log"
    printf '%s\t%s\t%s\t%s\t%s\n' "$pos" "$module" "$outcome" "$((t1 - t0))" "$name" >> "$OUT/results.tsv"
    echo "#$pos $module $outcome $((t1 - t0))s $name"
done < "$OUT/order.txt"
git -C "$SCRATCH/src-tree" status --porcelain >/dev/null 2>&1 || true
echo
cat "$OUT/header.txt"
score "$OUT"

#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Runs a pelletdem study on a Slurm cluster as a job array: one array task per run of the design,
# then one collect job when every task has ended (results.csv, and the analysis with --analyze).
#
#   scripts/slurm_study.sh STUDY.toml [options] [-- sbatch options...]
#     --cpus C          CPUs (and simulation threads) per run (default 4)
#     --at-once M       at most M runs at the same time (the array's %M throttle)
#     --time T          time limit of each run, as sbatch --time (default 24:00:00)
#     --set KEY=VALUE   override a case key in every run (repeat); also given to the collect step
#     --analyze         collect with --analyze
#     --dry-run         print the sbatch commands instead of submitting
#
# Array task i runs the i-th run in the design's (randomised) run order, as
#   pelletdem doe run STUDY --only <its std order> --threads C
# in STUDY_DIR/runs/run_<std order>/; a task that is resubmitted keeps a finished run and redoes
# a half-finished one, like `doe run` on one machine. The pelletdem binary is $PDEM (default
# build/release/pelletdem of this repository); the study folder must be on a shared file system.
# The script calls itself inside the jobs (--task, --collect).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
pdem="${PDEM:-$here/../build/release/pelletdem}"

mode=submit
case "${1:-}" in
  --task) mode=task; shift ;;
  --collect) mode=collect; shift ;;
  -h|--help|"") sed -n '2,20p' "$0"; exit 0 ;;
esac
study="$1"; shift
cpus=4 at_once="" time_limit="24:00:00" analyze="" dry=""
sets=() sbatch_extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --cpus) cpus="$2"; shift 2 ;;
    --at-once) at_once="%$2"; shift 2 ;;
    --time) time_limit="$2"; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    --analyze) analyze="--analyze"; shift ;;
    --dry-run) dry=1; shift ;;
    --) shift; sbatch_extra=("$@"); break ;;
    *) echo "slurm_study.sh: unknown option $1" >&2; exit 2 ;;
  esac
done

# STUDY_DIR from `doe plan`, which also writes design.csv (std_order,run_order,...).
plan_out="$("$pdem" doe plan "$study" -q ${sets[@]+"${sets[@]}"})"
study_dir="$(printf '%s\n' "$plan_out" | sed -n 's/^-> \(.*\)\/design\.csv, .*/\1/p')"
[ -n "$study_dir" ] || { echo "slurm_study.sh: cannot find the study folder" >&2; exit 1; }
runs=$(($(wc -l < "$study_dir/design.csv") - 1))

case "$mode" in
  task)
    i="${SLURM_ARRAY_TASK_ID:?not inside a job array task}"
    std=$(awk -F, -v i="$i" 'NR > 1 && $2 == i { print $1 }' "$study_dir/design.csv")
    [ -n "$std" ] || { echo "slurm_study.sh: no run with run order $i" >&2; exit 2; }
    exec "$pdem" doe run "$study" --only "$std" --threads "${SLURM_CPUS_PER_TASK:-$cpus}" \
      ${sets[@]+"${sets[@]}"}
    ;;
  collect)
    exec "$pdem" doe collect "$study" $analyze ${sets[@]+"${sets[@]}"}
    ;;
esac

# Inside a job the script runs from Slurm's spool: give it absolute paths.
pdem="$(cd "$(dirname "$pdem")" && pwd)/$(basename "$pdem")"
study="$(cd "$(dirname "$study")" && pwd)/$(basename "$study")"
name="$(basename "${study%.toml}")"
mkdir -p "$study_dir/slurm"
array_cmd=(sbatch --parsable --export="ALL,PDEM=$pdem" --job-name="$name" --array="1-$runs$at_once"
  --cpus-per-task="$cpus" --ntasks=1 --time="$time_limit"
  --output="$study_dir/slurm/run_order_%a.out" ${sbatch_extra[@]+"${sbatch_extra[@]}"}
  "$0" --task "$study" --cpus "$cpus" ${sets[@]+"${sets[@]}"})
if [ -n "$dry" ]; then
  printf '%q ' "${array_cmd[@]}"; echo
  echo "sbatch --dependency=afterany:<array job id> ... $0 --collect $study"
  exit 0
fi
array_id="$("${array_cmd[@]}")"
array_id="${array_id%%;*}"
collect_id="$(sbatch --parsable --export="ALL,PDEM=$pdem" --job-name="$name-collect" --dependency="afterany:$array_id" \
  --cpus-per-task=1 --ntasks=1 --time=01:00:00 --output="$study_dir/slurm/collect.out" \
  ${sbatch_extra[@]+"${sbatch_extra[@]}"} "$0" --collect "$study" $analyze ${sets[@]+"${sets[@]}"})"
echo "study $name: $runs runs as array job $array_id, collect job ${collect_id%%;*}"
echo "  logs in $study_dir/slurm/, results in $study_dir/results.csv"

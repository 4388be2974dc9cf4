#!/usr/bin/env bash
# Every learning experiment behind docs/RESULTS.md (sections 2 and 3: the thesis, and the agent against its peers),
# with its seeds (seeds 0..runs-1, or from --first-seed). Each command resumes where it stopped
# when run again; the results go to runs/NAME/. On a 2-core machine the experiments took about 36 minutes
# in all (the sum of their wall times), the two held-out spreads about 7 more, the perceived preset's fit
# sweep about 10 more, the four deep-RL peers about 8 more.
# Usage: scripts/reproduce_results.sh [WORKERS]
set -euo pipefail
workers="${1:-2}"
run() { echo "== putter experiment $*" >&2; /usr/bin/time -f "   wall %e s" putter experiment "$@" --workers "$workers"; }
python scripts/calibrate_putter.py  # prints tuned's putter calibration (tests/test_putter_calibration.py: the preset holds it)
run table5 --runs 500 --out runs/table5
run generalize --runs 200 --out runs/generalize
run generalize --preset general --runs 200 --out runs/generalize_general
python scripts/heldout_spread.py runs/generalize --bases 20000,30000,40000,50000,60000 --workers "$workers"
run generalize --preset perceived --runs 200 --out runs/generalize_perceived
python scripts/heldout_spread.py runs/generalize_perceived --bases 20000,30000,40000,50000,60000 --workers "$workers"
python scripts/perception_fit.py --bases 30000,40000 --spacings 0,0.3,0.4,0.5,0.6,0.7,0.8 --workers "$workers"
python scripts/perception_fit.py --bases 30000,40000 --spacings 0,0.5 --noise-m 0 --workers "$workers"
run table6 --runs 500 --episodes 1 --out runs/table6
run table5 --runs 500 --first-seed 500 --episodes 1 --out runs/table5_seeds500
run table6 --runs 500 --first-seed 500 --episodes 1 --out runs/table6_seeds500
run one_by_one --runs 50 --episodes 5 --out runs/one_by_one
run transfer --runs 20 --episodes 5 --max-putts 300 --out runs/transfer
run table5 --preset tuned --runs 1000 --episodes 1 --out runs/tuned
run table5 --preset perceived --runs 1000 --episodes 1 --out runs/perceived
run baselines --runs 20 --out runs/baselines  # cma_es and bayes_opt: pip install -e '.[peers]'
run baselines --runs 50 --methods integrated,golfer --out runs/baselines50
run baselines --runs 200 --out runs/baselines200
run baselines --runs 200 --methods integrated --preset perceived --out runs/baselines200_perceived
run oracle --runs 20 --out runs/oracle
run oracle --runs 200 --out runs/oracle200
run table4 --runs 6 --episodes 1 --out runs/table4
python scripts/oracle_maps.py runs/oracle --seeds 19,0,2 --points 31 --swing-span 0.4 --yaw-span 3 --workers "$workers" \
    --out docs/figures/oracle_windows.png
# the deep-RL peer (pip install torch==2.13.0 && pip install -e '.[deeprl]')
drl() { python scripts/deep_rl_peer.py --putts-per-green 5 --net-arch 64,64 --seed 0 "$@"; }
drl --budget-multiple 1 --out runs/sac_x1
drl --budget-multiple 50 --out runs/sac_x50
drl --algo ppo --learning-rate 0.0003 --batch-size 32 --budget-multiple 1 --out runs/ppo_x1
drl --algo ppo --learning-rate 0.0003 --batch-size 32 --budget-multiple 50 --out runs/ppo_x50

#!/usr/bin/env bash
# The README's first command: installs dependencies, builds, and runs the main job.
# Until the sampler lands (issue 3) the main job is a kinetic-theory T(phi) curve at
# the seed's parameters with the Jenkins-Mancini contact values.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
mkdir -p results
./build/bin/granmix predict --phi-range 0.05:0.80:16 --q 0.476 --xs 0.5 --alpha 0.94 --Tb 34.175 \
  --chi-model jenkins-mancini --format csv -o results/T_of_phi.csv
./build/bin/granmix predict --phi-range 0.05:0.80:16 --q 0.476 --xs 0.5 --alpha 0.94 --Tb 34.175 \
  --chi-model jenkins-mancini --format table
echo "wrote results/T_of_phi.csv"

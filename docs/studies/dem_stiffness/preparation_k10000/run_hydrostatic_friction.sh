#!/bin/bash
# usage: run.sh P MU SEED
cd "$(dirname "$0")/../../../.."
mkdir -p out/prep
P=$1; MU=$2; SD=$3
out=out/prep/p${P}_mu${MU}_s${SD}
[ -f $out/summary.json ] && exit 0
build/rubble run examples/biaxial/bd_${P}mpa.toml --out $out --force --threads 1 \
  --set particles.count=350 --set seed=$SD --set stage[2].friction=$MU \
  --set 'stage[3].max_axial_strain_percent=2' --set output.plots=false > $out.log 2>&1

#!/bin/bash
cd "$(dirname "$0")/../../../.."
mkdir -p out/prep
for sd in 1194 2; do for p in 0.5 4; do
out=out/prep/two_p${p}_s${sd}
build/rubble run docs/studies/dem_stiffness/preparation_k10000/bd_${p}mpa_twohydro.toml --out $out --force --threads 1 --set particles.count=350 --set seed=$sd --set 'stage[4].max_axial_strain_percent=2' --set output.plots=false > $out.log 2>&1
out=out/prep/ang_p${p}_s${sd}
build/rubble run examples/biaxial/bd_${p}mpa.toml --out $out --force --threads 1 --set particles.count=350 --set seed=$sd --set particles.edges_min=4 --set particles.edges_max=6 --set 'stage[3].max_axial_strain_percent=2' --set output.plots=false > $out.log 2>&1
done; done; echo done > out/prep/done2

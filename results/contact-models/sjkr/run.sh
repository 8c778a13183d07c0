#!/usr/bin/env bash
# Cohesion (SJKR, k_c = 4e5 J/m3) against LIGGGHTS 3.8 on the same settled bed (README.md
# one folder up). From the repository root: results/contact-models/sjkr/run.sh; the steps
# are ../compare40.sh's, on this folder's inputs.
exec "$(dirname "$0")/../compare40.sh" sjkr

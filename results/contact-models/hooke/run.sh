#!/usr/bin/env bash
# The linear spring-dashpot (k_n = 2e4 N/m) against LIGGGHTS 3.8 on the same settled bed
# (README.md one folder up). From the repository root: results/contact-models/hooke/run.sh;
# the steps are ../compare40.sh's on this folder's inputs, with two LIGGGHTS atom types.
ATOM_TYPES=2 exec "$(dirname "$0")/../compare40.sh" hooke

#!/usr/bin/env bash
# Rolling resistance (EPSD2, mu_r = 0.1) against LIGGGHTS 3.8 on the same settled bed (README.md
# one folder up). From the repository root: results/contact-models/epsd2/run.sh; the steps
# are ../compare40.sh's, on this folder's inputs.
exec "$(dirname "$0")/../compare40.sh" epsd2

"""The thesis's figures reproduced with `nlos`: one module per page, run from the repository's root as

    PYTHONPATH=build/python /usr/bin/python3 -m reproduction.<page> --nlos build/nlos --out out/figures/<page> [--quick|--full]

(scripts/figures.sh runs them all). Pages: ch23 (Figs. 2.5, 3.2, 5.7), room (Fig. 2.7, Table 2.1),
psf (Figs. 4.3-4.5 from reconstructions), multibounce (Eq. 5.9), visibility (the rotating patch's
gap to the cone); analyses draws docs/reproduction.md from `nlos analyze`'s outputs. Shared:
common (arguments, process helpers, render-and-score steps), point_capture (point targets from the
measurement equation), multibounce_quadrature and multibounce_check (the independent reference for
orders 3-5). Nothing here imports a test file; python/tests imports the references from here.
"""

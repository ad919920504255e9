"""``drill-sim sweep``: stability maps and parameter sweeps over many cases.

``spec`` reads and checks a sweep file and spells out its grid of cases, ``cases`` runs a
chunk of cases (in any process), ``store`` keeps the results directory (written per chunk,
resumable), ``engines`` runs chunks in a local process pool or on a Dask cluster, and
``maps`` draws ``map.png``.
"""

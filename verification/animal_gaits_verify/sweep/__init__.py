"""`gaits-sweep`: grids of co-simulations on Dask workers, a results table, a report and the
robustness scorecard.

- grid.py: the TOML grid format and its cells (ids, descriptions);
- cell.py: one cell in a worker process (the per-process FMU archive, fmi2Reset instances);
- table.py: DIR/results.csv and its schema;
- runner.py: LocalCluster or a running scheduler, retries, resume, progress;
- report.py: DIR/report.html and the per-cell perturbation files;
- scorecard.py: the README's robustness table from a results table;
- bench.py: cells per minute with 1 and 2 workers and the overhead per cell;
- cli.py: the command line.
"""

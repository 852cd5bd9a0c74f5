"""
The paper's evaluation (section 5): parameter sweeps, aggregation, figures, claims.

``profiles`` names a sweep grid, ``runner`` flies one mission, ``store`` keeps
finished runs on disk (resumable), ``sweep`` runs a grid on local processes or a
Dask cluster, ``aggregate`` turns runs into tables, ``figures`` draws Figures
12-16, ``claims`` checks the paper's claims against our numbers and ``report``
writes every output file. ROS-free.
"""

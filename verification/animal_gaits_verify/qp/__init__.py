"""Independent verification of the QPs the Rust controller solved (`gaits-verify qp DIR`).

Modules:
    load          read and validate the dumps (<dir>/{mpc,wbc}.jsonl, schema animal_gaits.qp_dump.v1)
    osqp_check    (a) OSQP re-solves the exported standard form
    casadi_mpc    (b) the MPC rebuilt from the raw inputs in CasADi (condensed), solved by qpOASES
    casadi_wbc    (b) the WBC rebuilt from the raw inputs in CasADi, dynamics from Pinocchio
    casadi_common the solver plugin choice and result record shared by the two
    kkt           (c) Rust's KKT residuals in numpy
    report        aggregation, JSON and the printed table
    verify        the driver: every QP through (a), (b), (c)
"""

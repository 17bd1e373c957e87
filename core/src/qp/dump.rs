//! QP dump records: every solved MPC and WBC QP, written one JSON object per line to
//! `<dir>/mpc.jsonl` and `<dir>/wbc.jsonl` (schema `animal_gaits.qp_dump.v1`, documented in
//! verification/README.md). Dumping is a diagnostic mode: it allocates while serializing, so it is
//! off unless the FMU parameter `qp_dump_dir` is set.

use super::solver::QpSolver;
use clarabel::algebra::CscMatrix;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

pub const DUMP_SCHEMA: &str = "animal_gaits.qp_dump.v1";

#[derive(Serialize)]
pub struct CscRecord<'a> {
    pub m: usize,
    pub n: usize,
    pub colptr: &'a [usize],
    pub rowval: &'a [usize],
    pub nzval: &'a [f64],
}

impl<'a> From<&'a CscMatrix<f64>> for CscRecord<'a> {
    fn from(c: &'a CscMatrix<f64>) -> Self {
        CscRecord {
            m: c.m,
            n: c.n,
            colptr: &c.colptr,
            rowval: &c.rowval,
            nzval: &c.nzval,
        }
    }
}

#[derive(Serialize)]
pub struct StandardFormRecord<'a> {
    /// "min ½xᵀPx + qᵀx s.t. A x + s = b, s in {0}^m_eq x R+^m_ineq; P upper triangle"
    pub form: &'static str,
    pub n: usize,
    pub m_eq: usize,
    pub m_ineq: usize,
    #[serde(rename = "P")]
    pub p: CscRecord<'a>,
    pub q: &'a [f64],
    #[serde(rename = "A")]
    pub a: CscRecord<'a>,
    pub b: &'a [f64],
}

#[derive(Serialize)]
pub struct SolutionRecord<'a> {
    pub status: super::QpStatus,
    pub x: &'a [f64],
    pub z: &'a [f64],
    pub objective: f64,
    pub iterations: u32,
    pub solve_time: f64,
}

#[derive(Serialize)]
pub struct DumpRecord<'a, I: Serialize> {
    pub schema: &'static str,
    pub kind: &'static str,
    pub id: String,
    pub time: f64,
    pub robot: &'a str,
    pub inputs: &'a I,
    pub standard_form: StandardFormRecord<'a>,
    pub solution: SolutionRecord<'a>,
}

/// Appends records to `<dir>/<kind>.jsonl`. The file is opened per record, not kept open behind
/// a buffer: each record is on disk, whole, when `write` returns, so a co-simulation that is
/// killed or crashes (or an importer that never frees the instance) still leaves every dumped QP
/// readable. Dump mode is diagnostic and allocates anyway; the open per record is affordable.
#[derive(Debug, Clone)]
pub struct QpDumper {
    dir: PathBuf,
    mpc_count: u64,
    wbc_count: u64,
}

impl QpDumper {
    pub fn new(dir: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        Ok(QpDumper {
            dir: dir.to_path_buf(),
            mpc_count: 0,
            wbc_count: 0,
        })
    }

    pub fn write<I: Serialize>(
        &mut self,
        kind: &'static str,
        time: f64,
        robot: &str,
        inputs: &I,
        qp: &QpSolver,
    ) -> std::io::Result<()> {
        let counter = if kind == "mpc" {
            &mut self.mpc_count
        } else {
            &mut self.wbc_count
        };
        *counter += 1;
        let number = *counter;
        let (p, a) = qp.matrices();
        let record = DumpRecord {
            schema: DUMP_SCHEMA,
            kind,
            id: format!("{robot}-{kind}-{number:06}"),
            time,
            robot,
            inputs,
            standard_form: StandardFormRecord {
                form: "min 0.5 x'Px + q'x s.t. A x + s = b, s in {0}^m_eq x R+^m_ineq; P stored as its upper triangle",
                n: qp.n(),
                m_eq: qp.m_eq,
                m_ineq: qp.m() - qp.m_eq,
                p: p.into(),
                q: &qp.q,
                a: a.into(),
                b: &qp.b,
            },
            solution: SolutionRecord { status: qp.summary.status, x: &qp.x, z: &qp.z, objective: qp.summary.objective, iterations: qp.summary.iterations, solve_time: qp.summary.solve_time },
        };
        let mut line = serde_json::to_vec(&record).map_err(std::io::Error::other)?;
        line.push(b'\n');
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(self.dir.join(format!("{kind}.jsonl")))?;
        f.write_all(&line)
    }
}

//! Ensembles across MPI ranks (feature `mpi`, rsmpi on the system's
//! MPI): realisation `i` goes to rank `i mod size`, each rank summarises
//! its own, and the partial summaries are reduced to rank 0, which has
//! exactly the serial result.
//!
//! The reduction is exact: formation counts are integers summed by
//! `MPI_Reduce`, and gravity rows travel as the bit patterns of their
//! `f64`s in a realisation × station table where every row is nonzero
//! on one rank only (an integer sum of one pattern and zeros is that
//! pattern), so rank 0 computes the statistics from the same numbers in
//! the same order as a serial run.
//!
//! A failure on one rank is shared before any reduction (a `MAX` of a
//! flag), so every rank returns an error instead of waiting forever.

use std::collections::BTreeMap;

use mpi::collective::SystemOperation;
use mpi::environment::Universe;
use mpi::traits::{Communicator, CommunicatorCollectives, Root};

use super::run::{check_size, finish, fixed, summarise, Ensemble, EnsembleConfig};
use super::summary::Summary;
use super::EnsembleError;
use crate::workflow::Project;

/// An initialised MPI environment (finalised when dropped).
pub struct Session {
    universe: Universe,
}

impl Session {
    /// Initialises MPI (once per process).
    pub fn start() -> Result<Session, EnsembleError> {
        let universe = mpi::initialize().ok_or_else(|| {
            EnsembleError::Mpi("MPI could not be initialised (or was already)".into())
        })?;
        Ok(Session { universe })
    }

    /// This process's rank.
    pub fn rank(&self) -> usize {
        self.universe.world().rank() as usize
    }

    /// The number of ranks.
    pub fn size(&self) -> usize {
        self.universe.world().size() as usize
    }

    /// Runs the ensemble over every rank; the whole [`Ensemble`] on rank
    /// 0, `None` on the others.
    pub fn run(
        &self,
        project: &Project,
        cfg: &EnsembleConfig,
        done: &(dyn Fn(u64) + Sync),
    ) -> Result<Option<Ensemble>, EnsembleError> {
        let world = self.universe.world();
        let (rank, size) = (self.rank() as u64, self.size() as u64);
        let project = fixed(project)?;
        let formations = project.data().formations.len();
        let local = check_size(cfg, formations).and_then(|_| {
            let mine: Vec<u64> = (0..cfg.realisations).filter(|i| i % size == rank).collect();
            summarise(&project, cfg, &mine, done)
        });
        // Everyone learns whether anyone failed before the reductions.
        let failed_here = u32::from(local.is_err());
        let mut failed_any = 0u32;
        world.all_reduce_into(&failed_here, &mut failed_any, SystemOperation::max());
        let local = match local {
            Err(e) => return Err(e),
            Ok(_) if failed_any != 0 => {
                return Err(EnsembleError::Mpi(format!(
                    "rank {rank}: another rank failed (its message says which realisation)"
                )))
            }
            Ok(s) => s,
        };
        let stations = cfg.stations.len();
        let rows = cfg.realisations as usize;
        let mut bits = vec![0u64; if stations > 0 { rows * stations } else { 0 }];
        for (i, row) in local.gravity() {
            let at = *i as usize * stations;
            for (b, g) in bits[at..at + stations].iter_mut().zip(row) {
                *b = g.to_bits();
            }
        }
        let root = world.process_at_rank(0);
        let n_local = local.realisations();
        if rank == 0 {
            let mut counts = vec![0u32; local.counts().len()];
            root.reduce_into_root(local.counts(), &mut counts[..], SystemOperation::sum());
            let mut all_bits = vec![0u64; bits.len()];
            if !bits.is_empty() {
                root.reduce_into_root(&bits[..], &mut all_bits[..], SystemOperation::sum());
            }
            let mut n = 0u64;
            root.reduce_into_root(&n_local, &mut n, SystemOperation::sum());
            let mut gravity = BTreeMap::new();
            if stations > 0 {
                for (i, row) in all_bits.chunks_exact(stations).enumerate() {
                    gravity.insert(i as u64, row.iter().map(|b| f64::from_bits(*b)).collect());
                }
            }
            let summary = Summary::from_parts(cfg.grid.len(), formations, n, counts, gravity)?;
            Ok(Some(finish(&project, cfg, summary)))
        } else {
            root.reduce_into(local.counts(), SystemOperation::sum());
            if !bits.is_empty() {
                root.reduce_into(&bits[..], SystemOperation::sum());
            }
            root.reduce_into(&n_local, SystemOperation::sum());
            Ok(None)
        }
    }
}

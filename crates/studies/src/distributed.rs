//! Distributed training (`peristalsis train --mpi`): the episodes of every CEM iteration spread over MPI ranks
//! (docs/distributed.md).
//!
//! Rank 0 reads the configuration, owns the trainer, the checkpoint and every output; it
//! sends the episode set-up (the scenario and the training config) once, so the other ranks
//! need no files. Each iteration it broadcasts the policy with the iteration's [`RolloutBatch`];
//! rank `r` of `N` runs the episodes [`block`]`(r, N, M)` on its own threads, re-deriving
//! the iteration's context and every episode's seeds from `(seed, iteration, episode)`; the
//! episodes are gathered on rank 0 in rank order, which is episode order, and the trainer
//! updates from them exactly as from a local run. So the run is the same, bit for bit, for
//! any number of ranks.
//!
//! Messages are JSON (`serde_json` with exact float round trips): a few hundred kB per
//! episode, negligible beside a simulated episode. A rank whose episodes fail replies with
//! the error, and rank 0 stops the run with it, naming the rank; a rank that dies is
//! detected by the MPI runtime, which ends the job. Either way the last checkpoint is the
//! last completed iteration, and `--resume` continues from it.

use crate::train::{train_with, training_factory, training_setup, TrainConfig, TrainOutcome};
use anyhow::{anyhow, bail, Context, Result};
use mpi::datatype::PartitionMut;
use mpi::topology::{Process, SimpleCommunicator};
use mpi::traits::*;
use mpi::{Count, Threading};
use peristalsis_rl::{block, iteration_context, EntericPolicy, Episode, Phase, RlError, RolloutBatch, RolloutExecutor};
use peristalsis_scenarios::environment::{PeristalsisFactory, Viscosity};
use peristalsis_scenarios::scenario::Scenario;
use serde::{Deserialize, Serialize};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

/// Rank 0's messages to every rank, broadcast. Generic so that rank 0 sends borrowed data
/// ([`Sent`]) and the others receive owned data ([`Received`]).
#[derive(Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Message<S, C, P> {
    /// The episode set-up, sent once before the first batch: the scenario and the training
    /// config, from which every rank builds the same environment factory.
    Setup { scenario: S, config: C },
    /// Run your block of this batch with this policy.
    Run { batch: RolloutBatch, policy: P },
    /// The run is over (finished or failed): return.
    Stop,
}

type Sent<'a> = Message<&'a Scenario, &'a TrainConfig, &'a EntericPolicy>;
type Received = Message<Scenario, TrainConfig, EntericPolicy>;

/// A rank's answer to [`Message::Run`], gathered on rank 0.
#[derive(Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Reply {
    /// The episodes of the rank's block, in episode order.
    Episodes(Vec<Episode>),
    /// Why the rank has no episodes (its first failing episode, or its set-up).
    Failed(String),
}

/// A fault to inject on a rank other than 0, for the tests of the failure paths
/// (`--mpi-fault RANK:ITERATION:MODE`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Fault {
    rank: i32,
    iteration: usize,
    exit: bool,
}

fn parse_fault(text: &str) -> Result<Fault> {
    let bad = || anyhow!("--mpi-fault must be RANK:ITERATION:exit or RANK:ITERATION:error, found `{text}`");
    let mut parts = text.split(':');
    let (Some(rank), Some(iteration), Some(mode), None) = (parts.next(), parts.next(), parts.next(), parts.next()) else {
        return Err(bad());
    };
    let exit = match mode {
        "exit" => true,
        "error" => false,
        _ => return Err(bad()),
    };
    let rank: i32 = rank.parse().map_err(|_| bad())?;
    if rank < 1 {
        bail!("--mpi-fault: RANK must be a rank other than 0 (rank 0 trains), found {rank}");
    }
    Ok(Fault { rank, iteration: iteration.parse().map_err(|_| bad())?, exit })
}

/// Where and how rank 0 trains.
pub struct MpiTraining<'a> {
    /// Output directory (rank 0 only): as [`crate::train::train`]'s.
    pub out: &'a Path,
    /// Continue the run in `out` from its last checkpoint.
    pub resume: bool,
    /// Testing the failure paths: `RANK:ITERATION:exit` makes that rank exit abruptly when
    /// asked to run that iteration, `RANK:ITERATION:error` makes it report an error instead.
    pub fault: Option<&'a str>,
}

/// `train --mpi` on this rank: rank 0 reads its config with `config` (only rank 0 does,
/// after MPI is up, so a bad config stops every rank cleanly), trains and returns the
/// outcome; the others serve episodes until rank 0 stops them and return `None`.
pub fn train_mpi(config: impl FnOnce() -> Result<TrainConfig>, run: &MpiTraining<'_>) -> Result<Option<TrainOutcome>> {
    let fault = run.fault.map(parse_fault).transpose()?;
    // Funneled: rayon's threads run episodes, only this thread calls MPI.
    let (universe, _) = mpi::initialize_with_threading(Threading::Funneled).context("initialising MPI (already initialised?)")?;
    let world = universe.world();
    let result = catch_unwind(AssertUnwindSafe(|| {
        if world.rank() == 0 {
            leader(&world, config, run).map(Some)
        } else {
            worker(&world, fault).map(|()| None)
        }
    }));
    match result {
        Ok(r) => r,
        // The panic message is printed already; a rank that unwinds and finalises would leave
        // the others waiting for it, so end the whole job.
        Err(_) => world.abort(101),
    }
}

/// Rank 0: set up, send the set-up, train with the MPI executor, and always stop the others.
fn leader(world: &SimpleCommunicator, config: impl FnOnce() -> Result<TrainConfig>, run: &MpiTraining<'_>) -> Result<TrainOutcome> {
    let mut executor = MpiExecutor { world };
    let result = (|| {
        let cfg = config()?;
        let setup = training_setup(&cfg)?;
        executor.send(&Sent::Setup { scenario: &setup.scenario, config: &cfg })?;
        train_with(&cfg, &setup, run.out, run.resume, true, &mut executor)
    })();
    let stopped = executor.send(&Sent::Stop);
    let outcome = result?;
    stopped?;
    Ok(outcome)
}

/// Rank 0's executor: broadcast the batch, run block 0 here, gather the other blocks.
struct MpiExecutor<'a> {
    world: &'a SimpleCommunicator,
}

impl MpiExecutor<'_> {
    fn send(&self, message: &Sent<'_>) -> Result<()> {
        let mut bytes = serde_json::to_vec(message).context("encoding the message to the ranks")?;
        broadcast_bytes(&self.world.process_at_rank(0), &mut bytes)
    }
}

impl RolloutExecutor<EntericPolicy, PeristalsisFactory> for MpiExecutor<'_> {
    fn run(
        &mut self,
        policy: &EntericPolicy,
        factory: &PeristalsisFactory,
        context: &Viscosity,
        batch: &RolloutBatch,
    ) -> Result<Vec<Episode>, RlError> {
        let phase = batch.phase.to_string();
        let fail = |reason: String| RlError::Executor { phase: phase.clone(), reason };
        let size = self.world.size() as usize;
        self.send(&Message::Run { batch: *batch, policy }).map_err(|e| fail(format!("{e:#}")))?;
        let own = batch.run(policy, factory, context, block(0, size, batch.episodes));
        let replies = gather_bytes(self.world, Vec::new()).map_err(|e| fail(format!("{e:#}")))?;
        // Rank order is episode order, so the first error met is the first failing episode.
        let mut episodes = own?;
        for (rank, bytes) in replies.iter().enumerate().skip(1) {
            let expected = block(rank, size, batch.episodes).len();
            match serde_json::from_slice::<Reply>(bytes) {
                Ok(Reply::Episodes(e)) if e.len() == expected => episodes.extend(e),
                Ok(Reply::Episodes(e)) => {
                    return Err(fail(format!("rank {rank} of {size} returned {} episodes for its {expected}", e.len())))
                }
                Ok(Reply::Failed(reason)) => return Err(fail(format!("rank {rank} of {size}: {reason}"))),
                Err(e) => return Err(fail(format!("rank {rank} of {size} sent an undecodable reply ({} bytes): {e}", bytes.len()))),
            }
        }
        Ok(episodes)
    }
}

/// A rank other than 0: build the factory from rank 0's set-up, run a block per batch,
/// until rank 0 says stop.
fn worker(world: &SimpleCommunicator, fault: Option<Fault>) -> Result<()> {
    let (rank, size) = (world.rank(), world.size() as usize);
    let root = world.process_at_rank(0);
    let mut factory: Result<PeristalsisFactory, String> = Err("no episode set-up received from rank 0".into());
    loop {
        let mut bytes = Vec::new();
        broadcast_bytes(&root, &mut bytes)?;
        let message: Received = match serde_json::from_slice(&bytes) {
            Ok(m) => m,
            Err(e) => {
                // Whether rank 0 now waits for a reply is unknown: end the job.
                eprintln!("error: rank {rank}: cannot decode rank 0's message (do all ranks run the same peristalsis binary?): {e}");
                world.abort(3)
            }
        };
        let (batch, policy) = match message {
            Message::Stop => return Ok(()),
            Message::Setup { scenario, config } => {
                factory = training_factory(&scenario, &config).map_err(|e| format!("building the episode set-up: {e:#}"));
                continue;
            }
            Message::Run { batch, policy } => (batch, policy),
        };
        let reply = match (&factory, batch.phase) {
            (Err(reason), _) => Reply::Failed(reason.clone()),
            (Ok(_), Phase::Training { iteration, .. }) if fault.is_some_and(|f| f.rank == rank && f.iteration == iteration) => {
                if fault.is_some_and(|f| f.exit) {
                    eprintln!("rank {rank}: injected fault: exiting at iteration {iteration}");
                    std::process::exit(3);
                }
                Reply::Failed(format!("injected fault at iteration {iteration}"))
            }
            (Ok(f), Phase::Training { seed, iteration }) => {
                let context = iteration_context(f, seed, iteration);
                match batch.run(&policy, f, &context, block(rank as usize, size, batch.episodes)) {
                    Ok(episodes) => Reply::Episodes(episodes),
                    Err(e) => Reply::Failed(e.to_string()),
                }
            }
            (Ok(_), Phase::Evaluation { .. }) => Reply::Failed("evaluation batches are not distributed".into()),
        };
        let bytes = serde_json::to_vec(&reply).or_else(|e| serde_json::to_vec(&Reply::Failed(format!("encoding the episodes: {e}"))))?;
        gather_bytes(world, bytes)?;
    }
}

/// Broadcasts `bytes` from `root` (its length first): on the root they are sent, elsewhere
/// they are replaced by what the root sent.
fn broadcast_bytes(root: &Process<'_>, bytes: &mut Vec<u8>) -> Result<()> {
    let mut len = bytes.len() as u64;
    if len > Count::MAX as u64 {
        bail!("a message of {len} bytes exceeds MPI's count limit of {} bytes", Count::MAX);
    }
    root.broadcast_into(&mut len);
    bytes.resize(len as usize, 0);
    root.broadcast_into(&mut bytes[..]);
    Ok(())
}

/// Gathers every rank's `bytes` on rank 0, in rank order (empty elsewhere).
fn gather_bytes(world: &SimpleCommunicator, bytes: Vec<u8>) -> Result<Vec<Vec<u8>>> {
    let root = world.process_at_rank(0);
    // A share too large to count is replaced by an error the root can read.
    let bytes = if bytes.len() > Count::MAX as usize {
        serde_json::to_vec(&Reply::Failed(format!(
            "rank {}: its episodes take {} bytes, over MPI's limit of {}",
            world.rank(),
            bytes.len(),
            Count::MAX
        )))?
    } else {
        bytes
    };
    if world.size() == 1 {
        // Nothing to gather (and Open MPI refuses a gather of nothing into nothing).
        return Ok(vec![bytes]);
    }
    let count = bytes.len() as Count;
    if world.rank() != 0 {
        root.gather_into(&count);
        root.gather_varcount_into(&bytes[..]);
        return Ok(Vec::new());
    }
    let mut counts = vec![0 as Count; world.size() as usize];
    root.gather_into_root(&count, &mut counts[..]);
    let mut displs = Vec::with_capacity(counts.len());
    let mut total: u64 = 0;
    for &c in &counts {
        let Ok(d) = Count::try_from(total) else {
            // The other ranks are inside the gather already: no clean way back, end the job.
            eprintln!("error: the gathered episodes exceed MPI's limit of {} bytes; use fewer episodes per iteration", Count::MAX);
            world.abort(4)
        };
        displs.push(d);
        total += c as u64;
    }
    let mut buf = vec![0u8; total as usize];
    {
        let mut partition = PartitionMut::new(&mut buf[..], &counts[..], &displs[..]);
        root.gather_varcount_into_root(&bytes[..], &mut partition);
    }
    Ok(counts.iter().zip(&displs).map(|(&c, &d)| buf[d as usize..(d + c) as usize].to_vec()).collect())
}

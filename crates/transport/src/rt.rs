//! Real-time setup of a wall-clock node, as Linux robot controllers do it
//! (ros2_control's realtime tools, the PREEMPT_RT guides): the process's
//! memory locked (`mlockall`, no page fault in the loop), its threads under
//! `SCHED_FIFO` at a priority, optionally pinned to one CPU, and a timer
//! slack of 1 ns so a timed wait wakes when asked.
//!
//! Each step that the process has no right to (no `CAP_SYS_NICE`, a
//! memory-lock limit) is reported and skipped: the node runs on without
//! it. Threads created after [`apply`] inherit its policy and affinity.
//!
//! ```no_run
//! let report = mrr_transport::rt::apply(&mrr_transport::rt::RtConfig { priority: 80, cpu: None });
//! for w in &report.warnings {
//!     eprintln!("warning: {w}");
//! }
//! ```

/// What to ask for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RtConfig {
    /// `SCHED_FIFO` priority, 1 (lowest) to 99.
    pub priority: u8,
    /// Pin to this CPU.
    pub cpu: Option<usize>,
}

/// The default `SCHED_FIFO` priority: above the kernel's threaded
/// interrupt handlers' 50, below its watchdogs' 99, as PREEMPT_RT guides
/// suggest for a control loop.
pub const DEFAULT_PRIORITY: u8 = 80;

/// What was set, and what could not be.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RtReport {
    /// Memory locked.
    pub locked: bool,
    /// `SCHED_FIFO` in effect, at this priority.
    pub fifo: Option<u8>,
    /// Pinned to this CPU.
    pub pinned: Option<usize>,
    /// Timer slack set to 1 ns.
    pub timer_slack: bool,
    /// Every step that failed, with why.
    pub warnings: Vec<String>,
}

/// Timer slack 1 ns for the calling thread (and the threads it creates):
/// needs no privilege, and a timed wait then wakes when asked rather than
/// up to 50 us later. Every wall-clock node sets it, `--rt` or not.
#[cfg(target_os = "linux")]
pub fn precise_timers() -> Result<(), String> {
    nix::sys::prctl::set_timerslack(1).map_err(|e| format!("timer slack: {e}"))
}

/// Elsewhere: nothing to set.
#[cfg(not(target_os = "linux"))]
pub fn precise_timers() -> Result<(), String> {
    Ok(())
}

/// Pin the calling thread to `cpu` only, nothing else.
#[cfg(target_os = "linux")]
pub fn pin(cpu: Option<usize>) -> RtReport {
    let mut r = RtReport::default();
    pin_into(cpu, &mut r);
    r
}

#[cfg(target_os = "linux")]
fn pin_into(cpu: Option<usize>, r: &mut RtReport) {
    if let Some(cpu) = cpu {
        let mut set = nix::sched::CpuSet::new();
        match set
            .set(cpu)
            .and_then(|()| nix::sched::sched_setaffinity(nix::unistd::Pid::from_raw(0), &set))
        {
            Ok(()) => r.pinned = Some(cpu),
            Err(e) => r
                .warnings
                .push(format!("pinning to CPU {cpu}: {e}: the node is not pinned")),
        }
    }
}

/// Elsewhere: nothing can be set.
#[cfg(not(target_os = "linux"))]
pub fn pin(_cpu: Option<usize>) -> RtReport {
    apply(&RtConfig {
        priority: DEFAULT_PRIORITY,
        cpu: None,
    })
}

/// Apply `opts` to the calling process (memory) and thread (scheduling,
/// affinity, timer slack).
#[cfg(target_os = "linux")]
pub fn apply(opts: &RtConfig) -> RtReport {
    use nix::sys::mman::{MlockAllFlags, mlockall};
    use thread_priority::{
        RealtimeThreadSchedulePolicy, ThreadPriority, ThreadPriorityValue, ThreadSchedulePolicy,
        set_thread_priority_and_policy, thread_native_id,
    };
    let mut r = RtReport::default();
    match mlockall(MlockAllFlags::MCL_CURRENT | MlockAllFlags::MCL_FUTURE) {
        Ok(()) => r.locked = true,
        Err(e) => r
            .warnings
            .push(format!("mlockall: {e}: memory stays pageable")),
    }
    let prio = opts.priority.clamp(1, 99);
    let fifo = ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo);
    match ThreadPriorityValue::try_from(prio)
        .map_err(|e| format!("{e:?}"))
        .and_then(|p| {
            set_thread_priority_and_policy(thread_native_id(), ThreadPriority::Crossplatform(p), fifo)
                .map_err(|e| format!("{e:?}"))
        }) {
        Ok(()) => r.fifo = Some(prio),
        Err(e) => r.warnings.push(format!(
            "SCHED_FIFO priority {prio}: {e} (needs CAP_SYS_NICE or an rtprio limit): the node runs under the normal scheduler"
        )),
    }
    pin_into(opts.cpu, &mut r);
    match nix::sys::prctl::set_timerslack(1) {
        Ok(()) => r.timer_slack = true,
        Err(e) => r.warnings.push(format!(
            "timer slack: {e}: timed waits may wake up to 50 us late"
        )),
    }
    r
}

/// Elsewhere: nothing can be set.
#[cfg(not(target_os = "linux"))]
pub fn apply(_opts: &RtConfig) -> RtReport {
    RtReport {
        warnings: vec!["real-time settings are implemented on Linux only".into()],
        ..RtReport::default()
    }
}

//! A small team of threads for the stepping loop. A step is a handful of
//! short parallel phases (drift, pairs, sums) with brief serial gaps; rayon's
//! idle workers fall asleep in those gaps and take longer to wake (tens to
//! hundreds of microseconds on a virtual machine) than a phase lasts at a few
//! thousand stones. The team's helpers instead spin for a while after each
//! job (as OpenMP's active wait and MPI's polling do) and only then park.
//! Jobs are lists of items, each handed to exactly one task; results come
//! back in item order, so reductions do not depend on the thread count.
//! A task must not hand work to the team it runs on (jobs do not nest).

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long an idle helper spins before it parks: longer than the serial
/// gaps of a step, short enough not to hold a core through other work.
const SPIN: Duration = Duration::from_millis(2);

/// The length of each of `parts` parts of `len` items (the last may be
/// shorter), at least 1.
pub fn part_len(len: usize, parts: usize) -> usize {
    len.div_ceil(parts.max(1)).max(1)
}

/// A job as the helpers see it: run task indices until none are left.
type Job<'a> = dyn Fn(usize) + Sync + 'a;

struct Shared {
    /// Incremented for every job (and once to stop the helpers).
    generation: AtomicU64,
    /// The current job; helpers take it under this lock and count themselves
    /// `active` while they hold it.
    job: Mutex<Option<&'static Job<'static>>>,
    tasks: AtomicUsize,
    next: AtomicUsize,
    active: AtomicUsize,
    sleeping: AtomicUsize,
    stop: AtomicBool,
    /// The first panic of a helper's task, rethrown by the caller.
    panic: Mutex<Option<Box<dyn Any + Send>>>,
    wake: Condvar,
    park: Mutex<()>,
}

/// The calling thread plus `threads - 1` helpers.
pub struct Team {
    threads: usize,
    shared: Arc<Shared>,
    helpers: Vec<JoinHandle<()>>,
}

impl Team {
    /// A team of `threads` (1: everything runs on the calling thread).
    pub fn new(threads: usize) -> Self {
        let shared = Arc::new(Shared {
            generation: AtomicU64::new(0),
            job: Mutex::new(None),
            tasks: AtomicUsize::new(0),
            next: AtomicUsize::new(0),
            active: AtomicUsize::new(0),
            sleeping: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
            panic: Mutex::new(None),
            wake: Condvar::new(),
            park: Mutex::new(()),
        });
        let helpers = (1..threads.max(1))
            .map(|k| {
                let shared = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("ballast-team-{k}"))
                    .spawn(move || helper(&shared))
                    .expect("spawn a team thread")
            })
            .collect();
        Team { threads: threads.max(1), shared, helpers }
    }

    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Runs `work` on every item, in parallel, and returns the results in
    /// item order.
    pub fn map<T: Send, R: Send>(&self, items: Vec<T>, work: impl Fn(T) -> R + Sync) -> Vec<R> {
        if self.helpers.is_empty() || items.len() <= 1 {
            return items.into_iter().map(work).collect();
        }
        let slots: Vec<Mutex<Option<T>>> = items.into_iter().map(|item| Mutex::new(Some(item))).collect();
        let results: Vec<Mutex<Option<R>>> = slots.iter().map(|_| Mutex::new(None)).collect();
        let task = |t: usize| {
            let item = slots[t].lock().expect("unpoisoned").take().expect("each item is taken once");
            let result = work(item);
            *results[t].lock().expect("unpoisoned") = Some(result);
        };
        self.run(slots.len(), &task);
        results.into_iter().map(|r| r.into_inner().expect("unpoisoned").expect("every task ran")).collect()
    }

    /// Runs tasks 0..tasks on the team and returns when all are done.
    fn run<'a>(&self, tasks: usize, task: &'a Job<'a>) {
        let s = &*self.shared;
        s.tasks.store(tasks, Ordering::SeqCst);
        s.next.store(0, Ordering::SeqCst);
        // SAFETY: the job is withdrawn below and every helper that took it
        // has let go of it before this function returns, so it never
        // outlives `task`.
        let job = unsafe { std::mem::transmute::<&'a Job<'a>, &'static Job<'static>>(task) };
        *s.job.lock().expect("unpoisoned") = Some(job);
        s.generation.fetch_add(1, Ordering::SeqCst);
        if s.sleeping.load(Ordering::SeqCst) > 0 {
            let _guard = s.park.lock().expect("unpoisoned");
            s.wake.notify_all();
        }
        let mine = catch_unwind(AssertUnwindSafe(|| take_tasks(s, task)));
        // Helpers that have not taken the job yet will find none; wait only
        // for those still running tasks.
        *s.job.lock().expect("unpoisoned") = None;
        while s.active.load(Ordering::Acquire) > 0 {
            std::hint::spin_loop();
        }
        if let Err(panic) = mine {
            std::panic::resume_unwind(panic);
        }
        // Taken out first: unwinding while holding the lock would poison it.
        let helper_panic = s.panic.lock().expect("unpoisoned").take();
        if let Some(panic) = helper_panic {
            std::panic::resume_unwind(panic);
        }
    }
}

impl Default for Team {
    fn default() -> Self {
        Team::new(1)
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        let s = &*self.shared;
        s.stop.store(true, Ordering::SeqCst);
        s.generation.fetch_add(1, Ordering::SeqCst);
        {
            let _guard = s.park.lock().expect("unpoisoned");
            s.wake.notify_all();
        }
        for helper in self.helpers.drain(..) {
            let _ = helper.join();
        }
    }
}

fn take_tasks(s: &Shared, task: &Job<'_>) {
    let tasks = s.tasks.load(Ordering::SeqCst);
    loop {
        let t = s.next.fetch_add(1, Ordering::AcqRel);
        if t >= tasks {
            return;
        }
        task(t);
    }
}

fn helper(s: &Shared) {
    let mut seen = 0;
    loop {
        seen = wait_for_job(s, seen);
        if s.stop.load(Ordering::SeqCst) {
            return;
        }
        let job = {
            let job = s.job.lock().expect("unpoisoned");
            if job.is_some() {
                s.active.fetch_add(1, Ordering::SeqCst);
            }
            *job
        };
        if let Some(job) = job {
            if let Err(panic) = catch_unwind(AssertUnwindSafe(|| take_tasks(s, job))) {
                s.panic.lock().expect("unpoisoned").get_or_insert(panic);
            }
            s.active.fetch_sub(1, Ordering::Release);
        }
    }
}

/// Spins, then parks, until the generation moves past `seen`; returns it.
fn wait_for_job(s: &Shared, seen: u64) -> u64 {
    let start = Instant::now();
    let mut spins = 0u32;
    loop {
        let now = s.generation.load(Ordering::SeqCst);
        if now != seen {
            return now;
        }
        std::hint::spin_loop();
        spins = spins.wrapping_add(1);
        if spins.is_multiple_of(1024) {
            if start.elapsed() > SPIN {
                break;
            }
            // Let other runnable threads in now and then (several teams or
            // a test harness sharing the cores).
            std::thread::yield_now();
        }
    }
    let mut guard = s.park.lock().expect("unpoisoned");
    s.sleeping.fetch_add(1, Ordering::SeqCst);
    loop {
        let now = s.generation.load(Ordering::SeqCst);
        if now != seen {
            s.sleeping.fetch_sub(1, Ordering::SeqCst);
            return now;
        }
        guard = s.wake.wait(guard).expect("unpoisoned");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_item_order() {
        for threads in [1, 2, 3] {
            let team = Team::new(threads);
            for round in 0..200 {
                let items: Vec<usize> = (0..round % 7 + 1).collect();
                let out = team.map(items.clone(), |k| k * k + round);
                assert_eq!(out, items.iter().map(|k| k * k + round).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn items_may_hold_mutable_borrows() {
        let team = Team::new(2);
        let mut data = vec![0u64; 1000];
        let chunks: Vec<&mut [u64]> = data.chunks_mut(100).collect();
        let sums = team.map(chunks, |chunk| {
            for (k, x) in chunk.iter_mut().enumerate() {
                *x = k as u64;
            }
            chunk.iter().sum::<u64>()
        });
        assert_eq!(sums, vec![4950; 10]);
        assert_eq!(data[999], 99);
    }

    #[test]
    fn a_parked_team_wakes_up() {
        let team = Team::new(2);
        assert_eq!(team.map(vec![1, 2], |x| x + 1), vec![2, 3]);
        std::thread::sleep(SPIN * 3);
        assert_eq!(team.map(vec![1, 2, 3], |x| x * 2), vec![2, 4, 6]);
    }

    #[test]
    fn a_panicking_task_panics_the_caller_and_the_team_goes_on() {
        let team = Team::new(2);
        for _ in 0..20 {
            let caught = catch_unwind(AssertUnwindSafe(|| {
                team.map(vec![1, 2, 3, 4], |x: i32| if x == 3 { panic!("boom") } else { x })
            }));
            let message = caught.expect_err("the panic reaches the caller");
            assert_eq!(message.downcast_ref::<&str>(), Some(&"boom"));
            assert_eq!(team.map(vec![1, 2], |x| x + 1), vec![2, 3]);
        }
    }
}

//! One piece of slow work (classifying the samples, loading a file) on a thread of its own,
//! whose result the app picks up when it is ready, so the view stays responsive meanwhile.
//! Like the refiner's thread it is never joined: dropping a task abandons its result.

use std::sync::{mpsc, Arc, Mutex};
use std::time::Duration;

/// Where a task is.
#[derive(Debug)]
pub enum Progress<T> {
    Running,
    Done(T),
    /// The work panicked (the panic hook has reported it).
    Failed,
}

/// A result on its way.
#[derive(Debug)]
pub struct Task<T> {
    rx: mpsc::Receiver<T>,
}

impl<T: Send + 'static> Task<T> {
    /// Runs `work` on a thread named `name` (or here and now, when no thread can be spawned).
    pub fn spawn(name: &str, work: impl FnOnce() -> T + Send + 'static) -> Task<T> {
        let (tx, rx) = mpsc::channel();
        let inline = tx.clone();
        // The work waits in a slot the thread takes it from, so that a failed spawn (which
        // drops its closure) leaves it here to run in place.
        let slot = Arc::new(Mutex::new(Some(work)));
        let theirs = Arc::clone(&slot);
        let take = |slot: &Mutex<Option<_>>| slot.lock().unwrap_or_else(|e| e.into_inner()).take();
        let spawned = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || {
                if let Some(work) = take(&theirs) {
                    let _ = tx.send(work());
                }
            });
        if spawned.is_err() {
            if let Some(work) = take(&slot) {
                let _ = inline.send(work());
            }
        }
        Task { rx }
    }

    /// The result if it has come, without waiting.
    pub fn poll(&self) -> Progress<T> {
        match self.rx.try_recv() {
            Ok(t) => Progress::Done(t),
            Err(mpsc::TryRecvError::Empty) => Progress::Running,
            Err(mpsc::TryRecvError::Disconnected) => Progress::Failed,
        }
    }

    /// Waits up to `timeout` for the result.
    pub fn wait(&self, timeout: Duration) -> Progress<T> {
        match self.rx.recv_timeout(timeout) {
            Ok(t) => Progress::Done(t),
            Err(mpsc::RecvTimeoutError::Timeout) => Progress::Running,
            Err(mpsc::RecvTimeoutError::Disconnected) => Progress::Failed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_when_ready_and_a_panic_is_a_failure() {
        let (go, wait) = mpsc::channel::<()>();
        let task = Task::spawn("test", move || {
            let _ = wait.recv();
            7
        });
        assert!(matches!(task.poll(), Progress::Running));
        go.send(()).unwrap();
        assert!(matches!(
            task.wait(Duration::from_secs(10)),
            Progress::Done(7)
        ));
        let failed: Task<u8> = Task::spawn("test", || panic!("on purpose"));
        assert!(matches!(
            failed.wait(Duration::from_secs(10)),
            Progress::Failed
        ));
    }
}

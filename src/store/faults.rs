//! Injected faults for tests of the store's write path: a [`FaultPlan`] given to
//! [`super::Store::with_faults`] makes the N-th file-system operation of the store (a write, an
//! fsync, a rename or a lock) fail with a chosen OS error, as a full disk (`ENOSPC`), a lost
//! permission (`EACCES`) or a failing device (`EIO`) would.
//!
//! Only a constructor argument enables it: no environment variable or file is read, so a
//! production store never injects anything. A plan without a fault counts the operations, which
//! is how a test learns the range of N to sweep.

use std::io;
use std::sync::atomic::{AtomicU64, Ordering};

/// A file-system operation of the store, where a fault can be injected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Op {
    /// Creating a temporary file and writing its bytes.
    Write,
    /// `fsync` of a file or of its directory.
    Fsync,
    /// The rename that publishes a file under its real name.
    Rename,
    /// Taking a key's or the store's lock.
    Lock,
}

/// Which operation fails, and how.
#[derive(Debug)]
pub struct FaultPlan {
    fail_at: Option<u64>,
    errno: i32,
    count: AtomicU64,
    failed: std::sync::Mutex<Option<Op>>,
}

impl FaultPlan {
    /// The `n`-th operation (counted from 1, over every [`Op`]) fails with OS error `errno`;
    /// every other one succeeds.
    pub fn fail_nth(n: u64, errno: i32) -> Self {
        FaultPlan {
            fail_at: Some(n),
            errno,
            count: AtomicU64::new(0),
            failed: std::sync::Mutex::new(None),
        }
    }

    /// No fault: only count the operations.
    pub fn count_only() -> Self {
        FaultPlan {
            fail_at: None,
            errno: 0,
            count: AtomicU64::new(0),
            failed: std::sync::Mutex::new(None),
        }
    }

    /// Operations so far.
    pub fn operations(&self) -> u64 {
        self.count.load(Ordering::SeqCst)
    }

    /// The operation the fault was injected into, if it was.
    pub fn injected(&self) -> Option<Op> {
        *self.failed.lock().expect("fault plan lock")
    }

    /// Count one operation; the planned one fails.
    pub(crate) fn check(&self, op: Op) -> io::Result<()> {
        let n = self.count.fetch_add(1, Ordering::SeqCst) + 1;
        if self.fail_at == Some(n) {
            *self.failed.lock().expect("fault plan lock") = Some(op);
            return Err(io::Error::from_raw_os_error(self.errno));
        }
        Ok(())
    }
}

/// Count `op` against the plan, if any.
pub(crate) fn check(plan: Option<&FaultPlan>, op: Op) -> io::Result<()> {
    plan.map_or(Ok(()), |p| p.check(op))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_planned_operation_fails() {
        let p = FaultPlan::fail_nth(3, libc::ENOSPC);
        let r: Vec<bool> = [Op::Write, Op::Fsync, Op::Rename, Op::Lock]
            .iter()
            .map(|&op| p.check(op).is_ok())
            .collect();
        assert_eq!(r, [true, true, false, true]);
        assert_eq!(p.injected(), Some(Op::Rename));
        assert_eq!(p.operations(), 4);
        let e = FaultPlan::fail_nth(1, libc::EIO)
            .check(Op::Write)
            .unwrap_err();
        assert_eq!(e.raw_os_error(), Some(libc::EIO));
        let c = FaultPlan::count_only();
        assert!((0..10).all(|_| c.check(Op::Write).is_ok()) && c.injected().is_none());
    }
}

//! Linux: a supervisor process between oprc and an external program, so that the program and
//! everything it starts end with its scenario or with oprc, however oprc ends.
//!
//! `oprc → supervisor → program → …`. The supervisor is the child `std::process::Command`
//! forks; it forks again, and that child goes on to exec the program. The supervisor is a
//! child subreaper, so every process the program starts stays below it, even one that calls
//! `setsid()` or whose parent exits. It ends them all (SIGKILL, generation by generation)
//! when:
//! - oprc ends the scenario (SIGTERM to the supervisor);
//! - oprc dies, by any signal, SIGKILL included: the supervisor's parent-death signal is
//!   SIGTERM;
//! - the program exits: then the supervisor exits with the program's status, which is what
//!   oprc reports.
//!
//! The program's own parent-death signal is SIGKILL, in case the supervisor is killed.
//!
//! The supervisor runs between `fork` and `exec` of a multi-threaded program, where only
//! async-signal-safe functions may be called: everything here is a plain system call on
//! stack memory; nothing allocates or takes a lock.

use std::io;
use std::os::unix::process::CommandExt;
use std::process::Command;

use libc::{c_int, pid_t, sigset_t};

/// Makes `command` start its program under a supervisor (see the module documentation).
pub(super) fn supervise(command: &mut Command) {
    // SAFETY: getpid(2) has no preconditions.
    let oprc = unsafe { libc::getpid() };
    // SAFETY: the closure runs in the forked child before exec and calls only
    // async-signal-safe functions (prctl, getppid, getpid, sigemptyset, sigaddset,
    // sigprocmask, fork, close_range/close, sigwaitinfo, waitpid, open, read, kill, signal,
    // setrlimit, _exit) on stack memory; it allocates nothing and takes no lock.
    unsafe {
        command.pre_exec(move || become_supervisor(oprc));
    }
}

/// The signals the supervisor waits for instead of being stopped by them.
const WATCHED: [c_int; 4] = [libc::SIGTERM, libc::SIGINT, libc::SIGHUP, libc::SIGCHLD];

/// In the forked child: returns `Ok` in the program's process (which std then execs); the
/// supervisor's process never returns.
fn become_supervisor(oprc: pid_t) -> io::Result<()> {
    // SAFETY (for the block): every call is an async-signal-safe system call on values and
    // stack memory of this function.
    unsafe {
        if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM as libc::c_ulong) != 0 {
            return Err(io::Error::last_os_error());
        }
        if libc::getppid() != oprc {
            // oprc died before the line above took effect.
            libc::_exit(1);
        }
        if libc::prctl(libc::PR_SET_CHILD_SUBREAPER, 1 as libc::c_ulong) != 0 {
            return Err(io::Error::last_os_error());
        }
        let mut watched: sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut watched);
        for signal in WATCHED {
            libc::sigaddset(&mut watched, signal);
        }
        // Blocked before the fork, so that no SIGCHLD is missed.
        libc::sigprocmask(libc::SIG_BLOCK, &watched, std::ptr::null_mut());
        let supervisor = libc::getpid();
        match libc::fork() {
            -1 => Err(io::Error::last_os_error()),
            0 => {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL as libc::c_ulong);
                if libc::getppid() != supervisor {
                    libc::_exit(1);
                }
                let mut none: sigset_t = std::mem::zeroed();
                libc::sigemptyset(&mut none);
                libc::sigprocmask(libc::SIG_SETMASK, &none, std::ptr::null_mut());
                Ok(())
            }
            program => supervise_until_done(program, &watched),
        }
    }
}

/// The supervisor: waits until oprc is done with the program or the program exits, ends
/// every process below, and exits as the program did.
///
/// # Safety
/// Only in the supervisor's process, with `watched` blocked.
unsafe fn supervise_until_done(program: pid_t, watched: &sigset_t) -> ! {
    // SAFETY (for the block): async-signal-safe system calls on stack memory.
    unsafe {
        // The pipes to oprc and std's exec-error pipe belong to the program: holding them
        // open would keep oprc from seeing the program's output close.
        close_all_fds();
        let mut status: Option<c_int> = None;
        loop {
            let signal = libc::sigwaitinfo(watched, std::ptr::null_mut());
            if signal == libc::SIGCHLD {
                reap_exited(program, &mut status);
                if status.is_some() {
                    break;
                }
            } else if signal > 0 {
                break;
            }
        }
        kill_descendants(program, &mut status);
        exit_as(status)
    }
}

/// Reaps every child that has exited (the program, or an orphan that came to us).
unsafe fn reap_exited(program: pid_t, status: &mut Option<c_int>) {
    loop {
        let mut s: c_int = 0;
        // SAFETY: waitpid(2) writes only `s`.
        let pid = unsafe { libc::waitpid(-1, &mut s, libc::WNOHANG) };
        if pid <= 0 {
            return;
        }
        if pid == program {
            *status = Some(s);
        }
    }
}

/// Kills the supervisor's children with SIGKILL and reaps them, over and over: a killed
/// process's own children come to the supervisor (it is their subreaper), until none is
/// left.
unsafe fn kill_descendants(program: pid_t, status: &mut Option<c_int>) {
    let mut buf = [0u8; 4096];
    loop {
        // SAFETY: open/read/close on a static path and a stack buffer.
        let n = unsafe {
            let fd = libc::open(
                c"/proc/thread-self/children".as_ptr(),
                libc::O_RDONLY | libc::O_CLOEXEC,
            );
            if fd < 0 {
                // No /proc (or a kernel without the children file): the program's process
                // group is what can still be reached; the supervisor goes with it.
                libc::kill(program, libc::SIGKILL);
                libc::kill(-libc::getpgrp(), libc::SIGKILL);
                libc::_exit(1);
            }
            let n = libc::read(fd, buf.as_mut_ptr().cast(), buf.len());
            libc::close(fd);
            n
        };
        if n <= 0 {
            return;
        }
        let pids = Pids {
            text: &buf[..n as usize],
        };
        for pid in pids.clone() {
            // SAFETY: kill(2) on our own child.
            unsafe {
                libc::kill(pid, libc::SIGKILL);
            }
        }
        for pid in pids {
            let mut s: c_int = 0;
            // SAFETY: waitpid(2) writes only `s`.
            if unsafe { libc::waitpid(pid, &mut s, 0) } == program {
                *status = Some(s);
            }
        }
    }
}

/// The process ids in the text of a `children` file: decimal numbers, each followed by a
/// space; a number cut off at the end of the buffer is left for the next read.
#[derive(Clone)]
struct Pids<'a> {
    text: &'a [u8],
}

impl Iterator for Pids<'_> {
    type Item = pid_t;
    fn next(&mut self) -> Option<pid_t> {
        loop {
            let end = self.text.iter().position(|&b| !b.is_ascii_digit())?;
            let (digits, rest) = self.text.split_at(end);
            self.text = &rest[1..];
            let mut pid: pid_t = 0;
            for &d in digits {
                pid = pid.checked_mul(10)?.checked_add(pid_t::from(d - b'0'))?;
            }
            if !digits.is_empty() {
                return Some(pid);
            }
        }
    }
}

/// Closes every file descriptor.
unsafe fn close_all_fds() {
    // SAFETY: close_range(2), getrlimit(2) and close(2) on plain integers.
    unsafe {
        if libc::syscall(libc::SYS_close_range, 0u32, u32::MAX, 0u32) == 0 {
            return;
        }
        let mut limit: libc::rlimit = std::mem::zeroed();
        let max = if libc::getrlimit(libc::RLIMIT_NOFILE, &mut limit) == 0 {
            limit.rlim_cur.min(65_536) as c_int
        } else {
            1024
        };
        for fd in 0..max {
            libc::close(fd);
        }
    }
}

/// Exits with the program's wait status: its exit code, or killed by its signal.
unsafe fn exit_as(status: Option<c_int>) -> ! {
    // SAFETY: async-signal-safe system calls on stack memory.
    unsafe {
        match status {
            Some(s) if libc::WIFEXITED(s) => libc::_exit(libc::WEXITSTATUS(s)),
            Some(s) if libc::WIFSIGNALED(s) => {
                let signal = libc::WTERMSIG(s);
                // Die by the same signal, without a core file of the supervisor.
                let no_core = libc::rlimit {
                    rlim_cur: 0,
                    rlim_max: 0,
                };
                libc::setrlimit(libc::RLIMIT_CORE, &no_core);
                libc::signal(signal, libc::SIG_DFL);
                let mut only: sigset_t = std::mem::zeroed();
                libc::sigemptyset(&mut only);
                libc::sigaddset(&mut only, signal);
                libc::sigprocmask(libc::SIG_UNBLOCK, &only, std::ptr::null_mut());
                libc::kill(libc::getpid(), signal);
                libc::_exit(128 + signal)
            }
            _ => libc::_exit(1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Pids;

    #[test]
    fn pids_are_read_from_a_children_file_and_a_cut_number_is_left() {
        let all: Vec<i32> = Pids { text: b"12 345 6" }.collect();
        assert_eq!(all, [12, 345]);
        assert_eq!(Pids { text: b"" }.count(), 0);
    }
}

//! A filesystem that fills up, for the tests that a full disk loses no result (issue #38).
//!
//! [`SmallDisk`] mounts a tmpfs of a chosen size (root only) and resizes it while it holds
//! files; where mounting is refused, [`under_file_size_limit`] runs a program under
//! `prlimit --fsize` with SIGXFSZ ignored, so that its writes past the limit fail with
//! "File too large" instead of killing it. Where neither works a test says so on stderr and
//! checks nothing: a skip, not a pass in disguise.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A tmpfs mounted on a directory, unmounted (lazily) when dropped.
pub struct SmallDisk {
    dir: PathBuf,
}

impl SmallDisk {
    /// Mounts a tmpfs of `bytes` on `dir` (created if missing); the reason when it cannot
    /// (not root, no `mount`, a container that forbids it).
    pub fn mount(dir: &Path, bytes: u64) -> Result<Self, String> {
        std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
        let out = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={bytes}"), "tmpfs"])
            .arg(dir)
            .output()
            .map_err(|e| format!("cannot run mount: {e}"))?;
        if !out.status.success() {
            return Err(String::from_utf8_lossy(&out.stderr).trim().to_string());
        }
        Ok(Self {
            dir: dir.to_path_buf(),
        })
    }

    /// Gives the filesystem `bytes` in all; what it holds stays.
    ///
    /// # Panics
    /// When the remount fails: the disk was mounted, so this is the test's failure.
    pub fn resize(&self, bytes: u64) {
        let out = Command::new("mount")
            .args(["-o", &format!("remount,size={bytes}")])
            .arg(&self.dir)
            .output()
            .expect("mount runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.dir).status();
    }
}

/// A command that runs `program` under a file size limit of `bytes`, SIGXFSZ ignored; add
/// the program's arguments with [`Command::args`].
pub fn under_file_size_limit(bytes: u64, program: impl AsRef<OsStr>) -> Command {
    let mut c = Command::new("sh");
    c.arg("-c")
        .arg("trap '' XFSZ; exec prlimit --fsize=\"$0\" -- \"$@\"")
        .arg(bytes.to_string())
        .arg(program);
    c
}

//! A directory for one unit test's files, removed when the test ends (passed or failed).

use std::path::{Path, PathBuf};

/// A fresh directory under the system's temporary one, named for the test and the process,
/// removed with everything in it when dropped.
pub(crate) struct ScratchDir(PathBuf);

impl ScratchDir {
    /// A fresh, empty directory for the test called `name`.
    pub(crate) fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("vengine-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    /// The path of `file` in this directory.
    pub(crate) fn join(&self, file: impl AsRef<Path>) -> PathBuf {
        self.0.join(file)
    }

    /// The directory itself.
    pub(crate) fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn the_directory_goes_with_the_test() {
    let kept;
    {
        let dir = ScratchDir::new("scratch-self-test");
        std::fs::write(dir.join("a.txt"), "a").unwrap();
        kept = dir.path().to_path_buf();
        assert!(kept.join("a.txt").is_file());
    }
    assert!(!kept.exists());
}

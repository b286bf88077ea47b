//! Where the CLI reads and writes: the built-in default fixtures (so every
//! command works from any folder), output flags where `-` is stdout, and
//! output files written atomically (`biped_study::AtomicFile`).

use anyhow::Result;
use biped_core::Validate;
use biped_study::AtomicFile;
use serde::de::DeserializeOwned;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A built-in fixture: its name in messages and its text. The texts are
/// copies in `crates/cli/defaults/` (so the package builds on its own),
/// kept identical to the workspace's `fixtures/` by a test.
pub(crate) struct Builtin {
    pub(crate) name: &'static str,
    pub(crate) text: &'static str,
}

/// The robot used when `--robot` is absent.
pub(crate) const ROBOT: Builtin = Builtin {
    name: "(built-in fixtures/robot/paper.ron)",
    text: include_str!("../defaults/robot-paper.ron"),
};

/// The gait used when `--gait` is absent.
pub(crate) const GAIT: Builtin = Builtin {
    name: "(built-in fixtures/gait/forward.ron)",
    text: include_str!("../defaults/gait-forward.ron"),
};

/// The controller used when `--controller` is absent.
pub(crate) const CONTROLLER: Builtin = Builtin {
    name: "(built-in fixtures/control/fuzzy.ron)",
    text: include_str!("../defaults/control-fuzzy.ron"),
};

/// A parameter input: a file given by a flag, or the built-in default.
pub(crate) struct Input<'a> {
    file: Option<&'a Path>,
    builtin: &'static Builtin,
}

impl<'a> Input<'a> {
    pub(crate) fn new(file: Option<&'a Path>, builtin: &'static Builtin) -> Self {
        Input { file, builtin }
    }

    /// The file's path, or the built-in's name, for messages and reports.
    pub(crate) fn label(&self) -> String {
        self.file.map_or_else(|| self.builtin.name.to_owned(), |p| p.display().to_string())
    }

    /// Reads, parses and validates it.
    pub(crate) fn load<T: DeserializeOwned + Validate>(&self) -> Result<T> {
        Ok(match self.file {
            Some(p) => biped_config::load(p)?,
            None => biped_config::parse(self.builtin.text, Path::new(self.builtin.name))?,
        })
    }
}

/// An output flag's value: `-` is stdout.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Dest {
    /// Standard output.
    Stdout,
    /// A file, written atomically.
    File(PathBuf),
}

impl Dest {
    pub(crate) fn parse(p: PathBuf) -> Self {
        if p.as_os_str() == "-" { Dest::Stdout } else { Dest::File(p) }
    }

    /// For messages: the path, or `stdout`.
    pub(crate) fn label(&self) -> String {
        match self {
            Dest::Stdout => "stdout".into(),
            Dest::File(p) => p.display().to_string(),
        }
    }
}

/// An open output: stdout, or a temporary that becomes the file on
/// [`Sink::finish`]. Dropped unfinished, the temporary is removed.
pub(crate) enum Sink<'a> {
    Stdout(&'a mut dyn Write),
    File(AtomicFile),
}

impl<'a> Sink<'a> {
    pub(crate) fn open(dest: &Dest, stdout: &'a mut dyn Write) -> Result<Self> {
        Ok(match dest {
            Dest::Stdout => Sink::Stdout(stdout),
            Dest::File(p) => Sink::File(AtomicFile::create(p)?),
        })
    }

    /// Flushes and, for a file, renames the temporary to the target.
    pub(crate) fn finish(self) -> Result<()> {
        match self {
            Sink::Stdout(w) => w.flush()?,
            Sink::File(f) => f.commit()?,
        }
        Ok(())
    }
}

impl Write for Sink<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Sink::Stdout(w) => w.write(buf),
            Sink::File(f) => f.write(buf),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Sink::Stdout(w) => w.flush(),
            Sink::File(f) => f.flush(),
        }
    }
}

//! Outputs that would destroy an input or each other: every command lists the files it reads
//! and the files it will write, and the check refuses the run before anything is
//! computed (`Outputs::check`) when an output is one of its inputs (`tonemap in.exr -o in.exr`), or two outputs
//! are one file (`probe -o p.exr --png p.exr`).
//!
//! Paths are compared as files, not as strings: `./a.exr`, `dir/../a.exr`, a symbolic link to
//! it and a hard link all name the same file (device and inode where it exists; the canonical
//! directory and the name where it does not yet). Devices and FIFOs are outputs any number of
//! times (`--json /dev/stdout`) and never inputs here. See docs/ARCHITECTURE.md, "Outputs".

use std::fmt;
use std::path::{Path, PathBuf};

/// One file, as the file system knows it.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Identity {
    /// An existing regular file: device and inode (so hard links compare equal).
    Inode(u64, u64),
    /// Not there yet: the canonical directory and the name it will get.
    Planned(PathBuf),
    /// A device, FIFO or socket: written through, never clobbered.
    Stream,
}

fn identity(path: &Path) -> Identity {
    use std::os::unix::fs::MetadataExt;
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_file() => Identity::Inode(meta.dev(), meta.ino()),
        Ok(meta) if meta.is_dir() => {
            Identity::Planned(std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()))
        }
        Ok(_) => Identity::Stream,
        Err(_) => {
            let dir = match path.parent() {
                Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                _ => PathBuf::from("."),
            };
            let dir = std::fs::canonicalize(&dir).unwrap_or(dir);
            Identity::Planned(match path.file_name() {
                Some(name) => dir.join(name),
                None => dir,
            })
        }
    }
}

/// Why a command's outputs were refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Clobber {
    /// An output is one of the inputs.
    OutputIsInput {
        /// What names the output (`-o`, `--png`, …).
        output_flag: String,
        output: PathBuf,
        input: PathBuf,
    },
    /// Two outputs are one file.
    SameOutput {
        first_flag: String,
        second_flag: String,
        path: PathBuf,
    },
}

impl fmt::Display for Clobber {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Clobber::OutputIsInput {
                output_flag,
                output,
                input,
            } => write!(
                f,
                "{output_flag} {}: that is the input {}; refusing to overwrite an input (choose another output name)",
                output.display(),
                input.display()
            ),
            Clobber::SameOutput {
                first_flag,
                second_flag,
                path,
            } => write!(
                f,
                "{first_flag} and {second_flag} both write {}: give each output its own file",
                path.display()
            ),
        }
    }
}

impl std::error::Error for Clobber {}

/// A command's planned outputs, each with the flag that names it.
#[derive(Debug, Default, Clone)]
pub struct Outputs {
    files: Vec<(String, PathBuf)>,
}

impl Outputs {
    /// No outputs yet.
    pub fn new() -> Outputs {
        Outputs::default()
    }

    /// Adds an output file named by `flag`.
    pub fn file(&mut self, flag: &str, path: impl AsRef<Path>) -> &mut Outputs {
        self.files
            .push((flag.to_string(), path.as_ref().to_path_buf()));
        self
    }

    /// Adds an output file if there is one.
    pub fn maybe(&mut self, flag: &str, path: Option<impl AsRef<Path>>) -> &mut Outputs {
        if let Some(p) = path {
            self.file(flag, p);
        }
        self
    }

    /// Adds the files `names` that the command writes in directory `dir` (named by `flag`).
    pub fn in_dir<S: AsRef<str>>(
        &mut self,
        flag: &str,
        dir: impl AsRef<Path>,
        names: impl IntoIterator<Item = S>,
    ) -> &mut Outputs {
        for name in names {
            let path = dir.as_ref().join(name.as_ref());
            self.file(flag, path);
        }
        self
    }

    /// Refuses the outputs if one is an input or two are one file.
    pub fn check<P: AsRef<Path>>(&self, inputs: &[P]) -> Result<(), Clobber> {
        let inputs: Vec<(Identity, &Path)> = inputs
            .iter()
            .map(|p| (identity(p.as_ref()), p.as_ref()))
            .collect();
        let mut seen: Vec<(Identity, &str)> = Vec::new();
        for (flag, path) in &self.files {
            let id = identity(path);
            if id == Identity::Stream {
                continue;
            }
            if let Some((_, input)) = inputs.iter().find(|(i, _)| *i == id) {
                return Err(Clobber::OutputIsInput {
                    output_flag: flag.clone(),
                    output: path.clone(),
                    input: input.to_path_buf(),
                });
            }
            if let Some((_, first)) = seen.iter().find(|(i, _)| *i == id) {
                return Err(Clobber::SameOutput {
                    first_flag: first.to_string(),
                    second_flag: flag.clone(),
                    path: path.clone(),
                });
            }
            seen.push((id, flag));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_that_is_an_input_is_refused_however_it_is_spelt() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.exr");
        std::fs::write(&input, "x").unwrap();
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        std::os::unix::fs::symlink(&input, dir.path().join("link.exr")).unwrap();
        std::fs::hard_link(&input, dir.path().join("hard.exr")).unwrap();
        for spelling in [
            "in.exr",
            "sub/../in.exr",
            "./in.exr",
            "link.exr",
            "hard.exr",
        ] {
            let mut out = Outputs::new();
            out.file("-o", dir.path().join(spelling));
            let err = out.check(&[&input]).unwrap_err();
            assert!(
                matches!(err, Clobber::OutputIsInput { .. }),
                "{spelling}: {err}"
            );
        }
        let mut fine = Outputs::new();
        fine.file("-o", dir.path().join("out.exr"));
        fine.check(&[&input]).unwrap();
    }

    #[test]
    fn two_outputs_in_one_file_are_refused_but_devices_are_not() {
        let dir = tempfile::tempdir().unwrap();
        let mut out = Outputs::new();
        out.file("-o", dir.path().join("p.exr"))
            .file("--png", dir.path().join("./p.exr"));
        let err = out.check::<&Path>(&[]).unwrap_err();
        assert_eq!(err.to_string().matches("p.exr").count(), 1, "{err}");
        assert!(err.to_string().contains("-o and --png"), "{err}");
        let mut streams = Outputs::new();
        streams
            .file("--json", "/dev/null")
            .file("--png", "/dev/null");
        streams.check::<&Path>(&[]).unwrap();
    }

    #[test]
    fn files_planned_in_a_directory_meet_an_input_there() {
        let dir = tempfile::tempdir().unwrap();
        let scene = dir.path().join("scene.glb");
        std::fs::write(&scene, "glb").unwrap();
        let mut out = Outputs::new();
        out.in_dir("-o", dir.path(), ["sun.exr", "scene.glb"]);
        assert!(out.check(&[&scene]).is_err());
    }
}
